"""Batches on a Dask cluster: --scheduler, check_many(client=...), on a real LocalCluster (loopback)."""

from __future__ import annotations

import json
import shutil

import pytest
from click.testing import CliRunner

import jumpcheck
from jumpcheck.cli import main
from jumpcheck.render import get
from tests.helpers import SAMPLES as SAMPLE_DIR

distributed = pytest.importorskip("distributed")


def invoke(*args, **kw):
    return CliRunner().invoke(main, [str(a) for a in args], **kw)


@pytest.fixture(scope="module")
def cluster():
    """Two single-threaded workers in this process, reached over TCP on the loopback."""
    with distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=False,
        protocol="tcp",
        host="127.0.0.1",
        dashboard_address=":0",  # the HTTP server on a free port (8787 may be taken)
    ) as cluster:
        yield cluster


@pytest.fixture
def runs(tmp_path):
    """Documents that pass, fail and cannot be read, in folders."""
    runs = tmp_path / "runs"
    (runs / "b").mkdir(parents=True)
    (runs / "a").mkdir()
    shutil.copy(SAMPLE_DIR / "string-lariat.json", runs / "b" / "z.json")
    shutil.copy(SAMPLE_DIR / "string-fold.npz", runs / "b" / "fold.npz")
    shutil.copy(SAMPLE_DIR / "string-bad-compatibility.json", runs / "a" / "bad-speed.json")
    (runs / "a" / "broken.json").write_text("{")
    (runs / "a" / "nan.json").write_text(
        (SAMPLE_DIR / "string-cayley.json").read_text().replace('"s0_dot": [', '"s0_dot": [NaN, ', 1)
    )
    return runs


@pytest.mark.slow
def test_scheduler_report_is_the_serial_and_the_parallel_report(cluster, runs):
    args = [runs, SAMPLE_DIR, "--format", "json", "--per-sample"]
    serial = invoke("validate", *args)
    parallel = invoke("validate", *args, "-j", "2")
    on_cluster = invoke("validate", *args, "--scheduler", cluster.scheduler_address)
    assert serial.exit_code == parallel.exit_code == on_cluster.exit_code == 2
    assert on_cluster.stdout == serial.stdout == parallel.stdout
    assert on_cluster.stderr == serial.stderr
    report = json.loads(on_cluster.stdout)
    assert [e["source"] for e in report["errors"]] == [f"{runs}/a/broken.json", f"{runs}/a/nan.json"]
    assert [c["passed"] for c in report["cases"][:3]] == [False, True, True]
    assert len(report["cases"]) == 3 + len(list(SAMPLE_DIR.glob("*.json")) + list(SAMPLE_DIR.glob("*.npz")))


def test_check_many_with_a_client_and_progress(cluster, runs):
    serial = jumpcheck.check_many([runs], per_sample=True)
    seen = []
    with distributed.Client(cluster) as client:
        remote = jumpcheck.check_many(
            [runs], per_sample=True, client=client, progress=lambda done, total: seen.append((done, total))
        )
        assert client.status == "running"  # a Client that was given is left open
    text = get("json")
    assert text.render(remote) == text.render(serial)
    assert seen == [(i, 5) for i in range(1, 6)]
    assert [e.source for e in remote.errors] == [f"{runs}/a/broken.json", f"{runs}/a/nan.json"]
    assert "not a finite number" in remote.errors[1].message


def test_standard_input_is_read_by_the_client(cluster, runs):
    text = (SAMPLE_DIR / "string-cayley.json").read_text()
    result = invoke(
        "validate", runs / "b", "-", "--scheduler", cluster.scheduler_address, "--format", "json", input=text
    )
    assert [c["source"] for c in json.loads(result.stdout)["cases"]] == [
        f"{runs}/b/fold.npz",
        f"{runs}/b/z.json",
        "-",
    ]
    assert result.exit_code == 0


def test_scheduler_from_the_configuration(cluster, runs, tmp_path, monkeypatch):
    (tmp_path / "jumpcheck.toml").write_text(f'scheduler = "{cluster.scheduler_address}"\nformat = "json"\n')
    monkeypatch.chdir(tmp_path)
    configured = invoke("validate", runs / "b")
    assert configured.exit_code == 0
    report, plain = (
        json.loads(configured.stdout),
        json.loads(invoke("validate", runs / "b", "--no-config", "--format", "json").stdout),
    )
    assert (report.pop("configuration"), plain.pop("configuration")) == ("jumpcheck.toml", None)
    assert report == plain
    (tmp_path / "jumpcheck.toml").write_text("scheduler = 8786\n")
    bad = invoke("validate", runs / "b")
    assert bad.exit_code == 2
    assert bad.stderr == (
        "jumpcheck.toml: scheduler: expected a scheduler's address (tcp://host:8786), got int\n"
    )


def test_an_unreachable_scheduler_is_one_line(runs, monkeypatch):
    monkeypatch.setattr("jumpcheck.cluster.CONNECT_TIMEOUT", 0.5)
    result = invoke("validate", runs / "b", "--scheduler", "tcp://127.0.0.1:1")
    assert result.exit_code == 2
    assert result.stderr.startswith("scheduler: cannot reach the scheduler tcp://127.0.0.1:1: ")
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.stderr


def test_a_file_whose_worker_dies_is_an_error_and_the_others_are_checked(tmp_path):
    """A task that kills its worker process (a crash in a library) on every try is recorded as
    an internal error of that file; the nanny restarts the worker and the others are checked."""
    from jumpcheck.cluster import run_files

    def check(path):
        if path.endswith("die.json"):
            import os

            os._exit(3)
        from jumpcheck.api import make_options
        from jumpcheck.batch import check_file

        return check_file(path, make_options())

    paths = [str(SAMPLE_DIR / "string-cayley.json"), "die.json", str(SAMPLE_DIR / "string-lariat.json")]
    import dask

    with (
        dask.config.set({"distributed.scheduler.allowed-failures": 0}),
        distributed.LocalCluster(
            n_workers=1,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=":0",
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        results = list(run_files(paths, check, client))
    assert [r.name for r in (results[0], results[2])] == ["Cayley's chain from a heap", "lariat"]
    assert results[1].source == "die.json"
    assert results[1].message.startswith("internal error (RuntimeError: the worker checking it died (")


@pytest.fixture
def not_a_scheduler():
    """A plain TCP server on the loopback that answers every connection with ``payload`` (set
    by the test), keeps it open for a second and closes it; stopped after the test."""
    import socket
    import threading

    server = socket.create_server(("127.0.0.1", 0))
    server.settimeout(0.2)
    state = {"payload": b"", "stop": False, "hold": 1.0}

    def serve():
        while not state["stop"]:
            try:
                conn, _ = server.accept()
            except OSError:
                continue
            with conn:
                conn.settimeout(state["hold"])
                try:
                    conn.sendall(state["payload"])
                    conn.recv(1 << 16)
                except OSError:
                    pass

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    yield f"tcp://127.0.0.1:{server.getsockname()[1]}", state
    state["stop"] = True
    thread.join(5)
    server.close()


def test_an_endpoint_that_is_not_a_scheduler_is_one_line(runs, not_a_scheduler, monkeypatch):
    """An HTTP server's reply was read as a Dask frame: "internal error (MemoryError: Unable to
    allocate 3.07 EiB ...)", and a traceback when the half-made Client was collected."""
    import struct

    address, state = not_a_scheduler
    monkeypatch.setattr("jumpcheck.cluster.CONNECT_TIMEOUT", 1)
    state["payload"] = b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n" * 4
    result = invoke("validate", runs / "b", "--scheduler", address)
    assert (result.exit_code, result.stdout) == (2, "")
    assert result.stderr == (
        f"scheduler: cannot reach the scheduler {address}: what answers there is not a Dask scheduler\n"
    )
    state["payload"], state["hold"] = b"", 2.5  # a port that accepts and says nothing
    with pytest.raises(jumpcheck.JumpcheckError, match=r"no answer within 1 s$"):
        jumpcheck.check_many([runs / "b"], client=address)
    # the length of a handshake, then garbage: distributed's own error, as one line
    state["payload"], state["hold"] = struct.pack("<Q", 100) + b"\xff" * 100, 1.0
    with pytest.raises(
        jumpcheck.JumpcheckError, match=r"^scheduler: cannot reach the scheduler tcp://"
    ) as err:
        jumpcheck.check_many([runs / "b"], client=address)
    assert "\n" not in str(err.value) and "internal error" not in str(err.value)
