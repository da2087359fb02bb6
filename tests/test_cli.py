import json
import subprocess
import sys

from thesis_lib import book
from thesis_lib.cli import main
from thesis_lib.core import registry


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
