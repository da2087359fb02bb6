import json
import subprocess
import sys

import pytest

from thesis_lib import book, cli
from thesis_lib.cli import main
from thesis_lib.core import registry, runner
from thesis_lib.navigation import agents, env


def test_list_shows_every_figure_with_its_notebook(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    for id in book.figure_ids():
        assert id in out and book.declared(id).notebook in out


def test_figure_ids_name_their_part_and_notebooks_exist():
    from conftest import ROOT

    for id in book.figure_ids():
        spec = book.declared(id)
        assert id.split("/")[0] in {"background", "pvf", "navigation", "highway"}, id
        assert (ROOT / spec.notebook).is_file(), spec.notebook


def test_reproduce_writes_png_and_json(tmp_path, capsys):
    assert main(["reproduce", "background/vi-vs-pi", "--profile", "smoke", "--out", str(tmp_path)]) == 0
    png = tmp_path / "background_vi-vs-pi.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    payload = json.loads((tmp_path / "background_vi-vs-pi.json").read_text())
    assert payload["profile"] == "smoke" and payload["id"] == "background/vi-vs-pi"
    assert len(payload["data"]["vi_pi_gap"]) == 3  # smoke: three random MDPs
    made = payload["provenance"]  # what computed it
    assert made["profile"] == "smoke" and made["library"] == runner.library_fingerprint()
    assert made["environment"] == runner.environment_fingerprint() and made["cpus"] >= 1
    assert made["packages"]["torch"].startswith("2.") and made["commit"] and made["date"].endswith("UTC")


def test_unknown_id_and_profile_are_clear_errors(capsys):
    assert main(["reproduce", "background/nope"]) == 2
    assert "figure ids" in capsys.readouterr().err
    assert main(["reproduce", "background/vi-vs-pi", "--profile", "fast"]) == 2
    assert "valid profiles: smoke, book, thesis" in capsys.readouterr().err


def test_claims_json(capsys):
    assert main(["claims", "--part", "background", "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["profile"] == "smoke"
    assert {c["id"] for c in payload["claims"]} >= {"background/C9", "background/C10", "background/C11"}
    verdicts = {c["id"]: c["verdict"] for c in payload["claims"]}
    assert set(verdicts.values()) <= {"confirmed", "partly", "refuted", "not testable"}
    # exact results: these hold at any budget, so anything but "confirmed" is a bug
    for id in ("background/C9", "background/C10", "background/contraction"):
        assert verdicts[id] == "confirmed", (id, verdicts[id])


def test_module_entry_point_runs():
    done = subprocess.run([sys.executable, "-m", "thesis_lib", "list"], capture_output=True, text=True)
    assert done.returncode == 0 and "background/vi-vs-pi" in done.stdout
    done = subprocess.run(
        [sys.executable, "-m", "thesis_lib", "claims", "--part", "nope"], capture_output=True, text=True
    )
    assert done.returncode == 2 and "parts with claims" in done.stderr


def test_reproduce_keeps_dots_of_figure_ids(tmp_path, monkeypatch):
    import matplotlib.pyplot as plt

    def tiny_plot(data):
        fig, ax = plt.subplots()
        ax.plot(data)
        return fig

    book.figure("pvf/fig-6.21")  # imports the Part, whose registrations the patch then replaces
    for id in ("pvf/fig-6.21", "pvf/fig-6.22"):
        monkeypatch.setitem(registry.FIGURES, id, registry.FigureSpec(id, lambda p: [1, 2], tiny_plot))
        book.reproduce(id, profile="smoke", out_dir=tmp_path)
    assert {p.name for p in tmp_path.iterdir()} == {
        "pvf_fig-6.21.png",
        "pvf_fig-6.21.json",
        "pvf_fig-6.22.png",
        "pvf_fig-6.22.json",
    }


def test_navigation_evaluate_prints_the_three_rates_with_intervals(capsys):
    assert cli.NAV_AGENTS == agents.AGENTS and cli.NAV_SUITES == env.SUITES
    argv = ["navigation", "evaluate", "--agent", "heuristic", "--episodes", "12", "--seed", "2024", "--json"]
    assert main([*argv, "--profile", "smoke"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["agent"] == "heuristic" and result["suite"] == "E0" and result["episodes"] == 12
    rates = [result[k]["rate"] for k in ("goal", "collision", "timeout")]
    assert sum(rates) == 1.0 and all(12 * r == round(12 * r) for r in rates)
    for k in ("goal", "collision", "timeout"):
        assert 0.0 <= result[k]["low"] <= result[k]["rate"] <= result[k]["high"] <= 1.0
        assert "Wilson" in result[k]["method"] and result[k]["per_seed"] == [result[k]["rate"]]
    # the working agent: every training seed of the profile plays the same episodes
    argv = ["navigation", "evaluate", "--agent", "working", "--episodes", "3", "--profile", "smoke", "--json"]
    assert main(argv) == 0
    result = json.loads(capsys.readouterr().out)
    assert len(result["training_seeds"]) == 2 and result["episodes"] == 6
    goal = result["goal"]
    assert len(goal["per_seed"]) == 2 and goal["rate"] == sum(goal["per_seed"]) / 2
    assert "over 2 seeds" in goal["method"] and 0.0 <= goal["low"] <= goal["high"] <= 1.0


def test_navigation_evaluate_names_the_flag_and_the_valid_values(capsys):
    for argv, flag, valid in (
        (["--agent", "best"], "--agent", "heuristic"),
        (["--agent", "thesis", "--suite", "E9"], "--suite", "E4-60"),
        (["--agent", "thesis", "--sensor", "sonar"], "--sensor", "depth"),
        (["--agent", "thesis", "--episodes", "0"], "--episodes", "positive integer"),
        (["--agent", "thesis", "--seed", "-1"], "--seed", "non-negative"),
    ):
        with pytest.raises(SystemExit):
            main(["navigation", "evaluate", *argv])
        err = capsys.readouterr().err
        assert flag in err and valid in err, err
    assert main(["navigation", "evaluate", "--agent", "sb3", "--sensor", "depth"]) == 2
    assert "laser only" in capsys.readouterr().err


@pytest.mark.slow
def test_execute_runs_one_notebook_and_keeps_its_figures(tmp_path, capsys):
    from conftest import ROOT

    page = ROOT / "notebooks" / "background" / "mdp_experiments.md"
    assert main(["execute", str(page), "--out", str(tmp_path)]) == 0
    written = tmp_path / "notebooks" / "background" / "mdp_experiments.ipynb"
    assert f"wrote {written}" in capsys.readouterr().out
    cells = json.loads(written.read_text())["cells"]
    outputs = [o for c in cells if c["cell_type"] == "code" for o in c["outputs"]]
    assert any("image/png" in o.get("data", {}) for o in outputs)
    assert main(["execute", str(ROOT / "README.md")]) == 2
    assert "not a notebook page" in capsys.readouterr().err


def test_version_prints_the_release_and_both_fingerprints(capsys):
    from thesis_lib.core import runner

    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0
    out = capsys.readouterr().out
    assert runner.library_fingerprint() in out and runner.environment_fingerprint() in out


def test_list_and_premises_speak_json_too(capsys):
    assert main(["list", "--json"]) == 0
    listing = json.loads(capsys.readouterr().out)
    assert [f["id"] for f in listing["figures"]] == book.figure_ids()
    assert {r["name"] for r in listing["stored"]} == set(book.stored_runs())
    assert main(["premises", "--json", "--profile", "smoke"]) == 0
    rows = json.loads(capsys.readouterr().out)["premises"]
    assert rows and all({"page", "sentence", "holds", "measured"} <= set(r) for r in rows)
