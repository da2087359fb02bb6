"""`make lab`'s server: JupyterLab with jupytext opens the book's MyST pages as notebooks."""

import json
import os
import secrets
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

from conftest import ROOT


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def get(url: str, token: str) -> dict:
    request = urllib.request.Request(url, headers={"Authorization": f"token {token}"})
    with urllib.request.urlopen(request, timeout=10) as response:
        return json.load(response)


def test_jupyterlab_opens_a_page_of_the_book_as_a_notebook(tmp_path):
    port, token = free_port(), secrets.token_hex(16)
    jupyter = Path(sys.executable).parent / "jupyter"
    server = subprocess.Popen(
        [
            str(jupyter),
            "lab",
            "--no-browser",
            "--ip",
            "127.0.0.1",
            f"--port={port}",
            f"--IdentityProvider.token={token}",
            f"--ServerApp.root_dir={ROOT}",
            *(["--allow-root"] if os.geteuid() == 0 else []),  # as make lab does: CI machines run as root
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env={"HOME": str(tmp_path), "PATH": str(jupyter.parent), "JUPYTER_RUNTIME_DIR": str(tmp_path)},
    )
    base = f"http://127.0.0.1:{port}"
    try:
        for _ in range(360):  # up to three minutes for the server to start (a busy machine is slow)
            try:
                get(f"{base}/api/status", token)
                break
            except (urllib.error.URLError, ConnectionError):
                time.sleep(0.5)
        else:
            raise AssertionError("JupyterLab did not start")
        page = get(f"{base}/api/contents/notebooks/pvf/goal_transfer.md?type=notebook&content=1", token)
        assert page["type"] == "notebook"
        cells = page["content"]["cells"]
        assert any(c["cell_type"] == "code" and "book.draw" in c["source"] for c in cells)
        assert page["content"]["metadata"]["kernelspec"]["name"] == "python3"
    finally:
        server.terminate()
        server.wait(timeout=30)
