"""Dask secure by default, bounded waits and TLS (issue 23, items 19-21).

Oracles: the kernel's socket table (/proc/net/tcp*, matched to this process's and its children's file
descriptors) for what a local cluster listens on; wall-clock deadlines for the bounded waits; a TLS
scheduler on 127.0.0.1 with certificates made here by the openssl command (a CA and one certificate it
signed) that must run points for a client with the files and refuse one without them.
"""

from __future__ import annotations

import math
import os
import socket
import subprocess
import threading
import time
from pathlib import Path

import pytest

from pysim.cli.main import main
from pysim.runs import dask_engine
from pysim.runs.dask_engine import DaskEngine
from pysim.runs.engines import EngineError, TlsFiles


def _descendants(pid: int) -> set[int]:
    found, todo = set(), [pid]
    while todo:
        p = todo.pop()
        found.add(p)
        for task in Path(f"/proc/{p}/task").glob("*"):
            try:
                todo.extend(int(c) for c in (task / "children").read_text().split())
            except FileNotFoundError:
                pass
    return found


def listening_addresses() -> set[str]:
    """Local addresses of every listening TCP socket this process or its children hold, as 'ip:port'."""
    inodes = set()
    for pid in _descendants(os.getpid()):
        for fd in Path(f"/proc/{pid}/fd").glob("*"):
            try:
                target = os.readlink(fd)
            except OSError:
                continue
            if target.startswith("socket:["):
                inodes.add(target[8:-1])
    found = set()
    for table, width in (("/proc/net/tcp", 8), ("/proc/net/tcp6", 32)):
        for line in Path(table).read_text().splitlines()[1:]:
            cols = line.split()
            local, state, inode = cols[1], cols[3], cols[9]
            if state != "0A" or inode not in inodes:  # 0A: LISTEN
                continue
            ip_hex, port_hex = local.split(":")
            if width == 8:
                ip = socket.inet_ntop(socket.AF_INET, bytes.fromhex(ip_hex)[::-1])
            else:
                raw = bytes.fromhex(ip_hex)
                ip = socket.inet_ntop(socket.AF_INET6, b"".join(raw[i:i + 4][::-1] for i in range(0, 16, 4)))
            found.add(f"{ip}:{int(port_hex, 16)}")
    return found


def only_loopback(addresses: set[str]) -> bool:
    return all(a.rsplit(":", 1)[0] in ("127.0.0.1", "::1") for a in addresses)


def status_of(engine: DaskEngine, path: str) -> int:
    """HTTP status of a page of the local cluster's scheduler web server."""
    import urllib.error
    import urllib.request

    host, port = next(iter(engine._cluster.scheduler.http_server._sockets.values())).getsockname()[:2]
    try:
        return urllib.request.urlopen(f"http://{host}:{port}{path}", timeout=10).status
    except urllib.error.HTTPError as exc:
        return exc.code


def test_a_local_cluster_listens_on_loopback_only_and_has_no_dashboard():
    before = listening_addresses()
    engine = DaskEngine(local_workers=1)
    try:
        opened = listening_addresses() - before
        assert opened, "the cluster's sockets were not found"
        assert only_loopback(opened), opened
        assert status_of(engine, "/status") == 404, "the dashboard must be off unless asked for"
        assert sorted(i for i, _ in engine.imap(math.hypot, [(0, (3.0, 4.0))])) == [0]
    finally:
        engine.close()


def test_the_dashboard_when_asked_for_is_on_loopback(capsys):
    before = listening_addresses()
    engine = DaskEngine(local_workers=1, dashboard=True)
    try:
        opened = listening_addresses() - before
        assert only_loopback(opened), opened
        link = engine.client.dashboard_link
        assert "127.0.0.1" in link and link in capsys.readouterr().err
        assert status_of(engine, "/status") == 200
    finally:
        engine.close()


def test_a_cluster_without_workers_stops_the_run_with_a_message():
    from distributed import LocalCluster

    cluster = LocalCluster(n_workers=0, host="127.0.0.1", dashboard_address=None)
    try:
        engine = DaskEngine(scheduler=cluster.scheduler_address, no_workers_seconds=2.0)
        started = time.monotonic()
        with pytest.raises(EngineError, match="no workers for 2 s"):
            list(engine.imap(math.hypot, [(0, (3.0, 4.0))]))
        assert time.monotonic() - started < 15
        engine.close()
    finally:
        cluster.close()


def _openssl(*args: str, cwd: Path) -> None:
    subprocess.run(["openssl", *args], cwd=cwd, check=True, capture_output=True)


@pytest.fixture(scope="module")
def certificates(tmp_path_factory) -> TlsFiles:
    """A CA and one certificate for 127.0.0.1 signed by it (server and client alike)."""
    d = tmp_path_factory.mktemp("tls")
    _openssl("req", "-x509", "-newkey", "rsa:2048", "-nodes", "-keyout", "ca.key", "-out", "ca.pem", "-days", "2",
             "-subj", "/CN=pysim test CA", cwd=d)
    _openssl("req", "-newkey", "rsa:2048", "-nodes", "-keyout", "node.key", "-out", "node.csr",
             "-subj", "/CN=127.0.0.1", cwd=d)
    (d / "ext.cnf").write_text("subjectAltName=IP:127.0.0.1\n")
    _openssl("x509", "-req", "-in", "node.csr", "-CA", "ca.pem", "-CAkey", "ca.key", "-CAcreateserial",
             "-out", "node.pem", "-days", "2", "-extfile", "ext.cnf", cwd=d)
    return TlsFiles(str(d / "ca.pem"), str(d / "node.pem"), str(d / "node.key"))


def test_a_tls_scheduler_runs_points_with_the_certificates_and_refuses_without(certificates, capsys):
    from distributed import LocalCluster
    from distributed.security import Security

    server = Security(tls_ca_file=certificates.ca_file, tls_scheduler_cert=certificates.cert,
                      tls_scheduler_key=certificates.key, tls_worker_cert=certificates.cert,
                      tls_worker_key=certificates.key, tls_client_cert=certificates.cert,
                      tls_client_key=certificates.key, require_encryption=True)
    cluster = LocalCluster(n_workers=1, threads_per_worker=1, protocol="tls", host="127.0.0.1", security=server,
                           dashboard_address=None)
    try:
        address = cluster.scheduler_address
        assert address.startswith("tls://127.0.0.1:")
        engine = DaskEngine(scheduler=address, tls=certificates)
        try:
            assert dict(engine.imap(math.hypot, [(0, (3.0, 4.0)), (1, (5.0, 12.0))])) == {0: 5.0, 1: 13.0}
        finally:
            engine.close()
        # the command line without the files: one line naming the options, no TypeError
        capsys.readouterr()
        status = main(["sweep", "--param", "Omega", "--start", "0.7", "--stop", "1.7", "--points", "2",
                       "--scheduler", address, "--out", str(Path(certificates.ca_file).parent / "out")])
        err = capsys.readouterr().err.strip()
        assert status == 2 and "--tls-ca-file" in err and len(err.splitlines()) == 1, err
    finally:
        cluster.close()


# last in the file: the abandoned handshake leaves a Dask loop thread behind in this process
@pytest.mark.parametrize("reply", [b"", b"HTTP/1.1 200 OK\r\nContent-Length: 2\r\n\r\nok"])
def test_a_scheduler_address_that_never_answers_is_given_up_in_bounded_time(monkeypatch, reply):
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen()
    held = []

    def accept() -> None:
        while True:
            try:
                conn, _ = server.accept()
            except OSError:
                return
            held.append(conn)
            if reply:
                conn.sendall(reply)

    threading.Thread(target=accept, daemon=True).start()
    monkeypatch.setattr(dask_engine, "HANDSHAKE_SECONDS", 3.0)
    started = time.monotonic()
    try:
        with pytest.raises(EngineError, match="no Dask scheduler answered"):
            DaskEngine(scheduler=f"tcp://127.0.0.1:{server.getsockname()[1]}")
        assert time.monotonic() - started < 10
    finally:
        server.close()
        for conn in held:
            conn.close()


def test_the_readme_has_the_security_section():
    """Issue 23.22: nothing said that a plain tcp:// scheduler runs pickled functions for anyone who can reach
    it, or that results travel as pickles.  The oracle: the issue's list of what the section must say (who can
    run code through a scheduler port, why TLS, why result folders from others are data only), checked as
    the facts' key words inside the README's security section (up to the next heading)."""
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    start = readme.find("### Security")
    assert start >= 0, "README.md has no '### Security' section"
    end = readme.find("\n#", start + 1)
    section = readme[start:end if end > 0 else None]
    for fact in ("pickled functions", "results come back as pickles", "tcp://", "--tls-ca-file", "--tls-cert",
                 "--tls-key", "127.0.0.1", "--dashboard", "data only", "never pickles", "--restart"):
        assert fact in section, f"the README's security section does not say {fact!r}"
