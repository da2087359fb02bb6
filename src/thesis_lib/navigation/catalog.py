"""The figures of Part II: id, title and the notebook that shows each.

Declared here, apart from the code that computes and draws them, so that ``python -m thesis_lib list``
reads them without importing the Part; :mod:`thesis_lib.navigation.plots` registers the same ids with
their compute and plot functions (a test keeps the two equal).
"""

from thesis_lib.core.registry import Declared

FIGURES: tuple[Declared, ...] = (
    Declared(
        "navigation/fig-5.1",
        "The same layout seen by the simulated laser and the simulated depth camera",
        "notebooks/navigation/environment.md",
    ),
    Declared(
        "navigation/fig-5.2",
        "Sampled 2-D training layouts for the laser and the depth camera",
        "notebooks/navigation/environment.md",
    ),
    Declared(
        "navigation/reward",
        "The step reward of eq. 5.3 under the ratio and the product readings",
        "notebooks/navigation/environment.md",
    ),
    Declared(
        "navigation/fig-5.3", "The DDPG actor, drawn from the torch module", "notebooks/navigation/agent.md"
    ),
    Declared(
        "navigation/fig-5.4", "The DDPG critic, drawn from the torch module", "notebooks/navigation/agent.md"
    ),
    Declared(
        "navigation/table-5.1",
        "Table 5.1: the exploration noise, executed, and the epsilon schedules",
        "notebooks/navigation/agent.md",
    ),
    Declared(
        "navigation/training",
        "DDPG training with the thesis's recipe in the 2-D world: return, outcomes, critic, noise",
        "notebooks/navigation/training.md",
    ),
    Declared(
        "navigation/ladder",
        "From the thesis's recipe to an agent that navigates: E0 outcomes rung by rung",
        "notebooks/navigation/ladder.md",
    ),
    Declared(
        "navigation/training-working",
        "The working agent's training, laser and depth camera: return, outcomes, critic, noise",
        "notebooks/navigation/ladder.md",
    ),
    Declared(
        "navigation/sb3-td3",
        "The working agent against stable-baselines3's TD3 with the same env and budget",
        "notebooks/navigation/ladder.md",
    ),
    Declared(
        "navigation/suites",
        "The trained agents on suites E0-E4: goal, collision and time-out rates",
        "notebooks/navigation/evaluation.md",
    ),
    Declared(
        "navigation/behaviour",
        "What the trained agents command on E0, episode by episode",
        "notebooks/navigation/evaluation.md",
    ),
    Declared(
        "navigation/trajectories",
        "Paths of the working agent's laser policy in the 2-D world",
        "notebooks/navigation/evaluation.md",
    ),
    Declared(
        "navigation/robustness",
        "The working agent's success against sensor noise and observation latency",
        "notebooks/navigation/evaluation.md",
    ),
    Declared(
        "navigation/sb3-reference",
        "The library's DDPG against stable-baselines3's DDPG",
        "notebooks/navigation/training.md",
    ),
    Declared(
        "navigation/ablations",
        "Ablations of the design choices: E0 outcomes and path quality",
        "notebooks/navigation/ablations.md",
    ),
    Declared(
        "navigation/working-ablations",
        "The working agent with batch normalisation or the raw distance put back: E0 and the large arenas",
        "notebooks/navigation/ablations.md",
    ),
    Declared(
        "navigation/early-exploration",
        "The first episodes of training under each exploration rule",
        "notebooks/navigation/ablations.md",
    ),
    Declared(
        "navigation/latency",
        "Inference latency per call: torch eager, TorchScript, onnxruntime (R12)",
        "notebooks/navigation/deployment.md",
    ),
    Declared(
        "navigation/node-timeline",
        "The policy node in the E3 stand-in: delay, v, omega, stops (R11)",
        "notebooks/navigation/deployment.md",
    ),
    Declared(
        "navigation/node-graph",
        "Nodes and topics of the ROS-like deployment (R13)",
        "notebooks/navigation/deployment.md",
    ),
    Declared(
        "navigation/watchdog",
        "The policy node with injected faults: the watchdog's zero commands",
        "notebooks/navigation/deployment.md",
    ),
    Declared(
        "navigation/headline",
        "Every trained agent of the Part on the same fixed E0 episodes",
        "notebooks/navigation/conclusions.md",
    ),
)

#: The Part's title in the book, and the claims the results overview (book/overview.md) lists
#: for it: the ones a reader of the thesis would ask about first.
TITLE = "Part II: map-less navigation with DDPG (thesis 001)"
HEADLINE_CLAIMS: tuple[str, ...] = ("C2", "C2b", "C3", "C11", "C12")

#: The notebook that shows this Part's claims ledger (:mod:`thesis_lib.navigation.ledger`).
LEDGER_NOTEBOOK = "notebooks/navigation/conclusions.md"

#: Stored reference runs of this Part: name -> the module that registers it.
STORED: dict[str, str] = {
    "navigation-ablations-book": "thesis_lib.navigation.ablation",
    "navigation-ladder-book": "thesis_lib.navigation.ladder",
    "navigation-working-ablations-book": "thesis_lib.navigation.ablation",
}
