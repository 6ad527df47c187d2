"""A sweep on a TLS scheduler: it runs with the credentials, and nobody without them gets in.

The scheduler is a ``LocalCluster`` in this process listening on ``tls://127.0.0.1`` with
credentials made for the test (``Security.temporary()`` written to files, as a user's would be).
"""

from __future__ import annotations

import csv
import os
import socket
import ssl
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from nicu_arm.cli import main

distributed = pytest.importorskip("distributed")
pytest.importorskip("cryptography")

GRID = "hidden=0,5;perturbation=0.1,0.233"


@dataclass(frozen=True)
class TlsScheduler:
    address: str
    ca_file: Path
    cert: Path
    key: Path

    def options(self) -> list[str]:
        return [
            "--dask-scheduler",
            self.address,
            "--tls-ca-file",
            str(self.ca_file),
            "--tls-cert",
            str(self.cert),
            "--tls-key",
            str(self.key),
        ]


def _write(path: Path, text: str) -> Path:
    descriptor = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(descriptor, "w") as stream:
        stream.write(text)
    return path


@pytest.fixture(scope="module")
def tls_scheduler(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TlsScheduler]:
    """Two worker threads behind a scheduler on tls://127.0.0.1 (mutual authentication)."""
    security = distributed.Security.temporary()
    files = tmp_path_factory.mktemp("credentials")
    ca = _write(files / "ca.pem", security.tls_ca_file)
    cert = _write(files / "client.pem", security.tls_client_cert)
    key = _write(files / "client.key", security.tls_client_key)
    cluster = distributed.LocalCluster(
        n_workers=1,
        threads_per_worker=2,
        processes=False,
        protocol="tls://",
        host="127.0.0.1",
        security=security,
        dashboard_address=None,
    )
    with cluster:
        yield TlsScheduler(cluster.scheduler_address, ca, cert, key)


def _sweep(out: Path, *where: str) -> int:
    args = ["sweep", "--method", "thesis", "--samples", "300", "--test-every", "100"]
    return main([*args, "--out", str(out), "--grid", GRID, *where])


def test_a_grid_runs_on_the_tls_scheduler_with_its_credentials(
    tls_scheduler: TlsScheduler, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert _sweep(tmp_path / "sweep", *tls_scheduler.options()) == 0
    printed = capsys.readouterr().out
    assert f"Dask scheduler {tls_scheduler.address} (2 threads)" in printed
    assert "4 trial(s) run now, 0 already complete" in printed
    rows = list(csv.DictReader((tmp_path / "sweep" / "results.csv").open()))
    assert len(rows) == 4 and all(float(r["mean_over_tests_mm"]) > 0 for r in rows)


def test_a_plain_tcp_client_is_refused(tls_scheduler: TlsScheduler) -> None:
    plain = tls_scheduler.address.replace("tls://", "tcp://")
    with pytest.raises(OSError):
        distributed.Client(plain, timeout="3s")


def _raw_tls(scheduler: TlsScheduler, with_certificate: bool) -> str:
    """Open a TLS connection that trusts the scheduler's CA, with or without the client's
    certificate, and wait 1 s: ``open`` if the scheduler keeps it, else why it ended."""
    host, port = scheduler.address.removeprefix("tls://").rsplit(":", 1)
    context = ssl.create_default_context(cafile=str(scheduler.ca_file))
    context.check_hostname = False
    if with_certificate:
        context.load_cert_chain(scheduler.cert, scheduler.key)
    with socket.create_connection((host, int(port)), timeout=1.0) as raw:
        try:
            with context.wrap_socket(raw) as tls:
                data = tls.recv(1)  # TLS 1.3 reports a missing certificate here
        except TimeoutError:
            return "open"
        except (ssl.SSLError, ConnectionError) as error:
            return f"refused: {error}"
    return "open" if data else "closed"


def test_a_tls_client_without_a_certificate_is_refused(tls_scheduler: TlsScheduler) -> None:
    """It trusts the scheduler (the CA) but has no key: the scheduler ends the connection."""
    assert _raw_tls(tls_scheduler, with_certificate=True) == "open"
    assert _raw_tls(tls_scheduler, with_certificate=False) != "open"


def test_a_client_with_another_key_is_refused(tls_scheduler: TlsScheduler) -> None:
    with pytest.raises(OSError, match="TLS certificate does not match"):
        distributed.Client(
            tls_scheduler.address, security=distributed.Security.temporary(), timeout="3s"
        )


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"scheme": "tcp"}, "plain tcp://: anyone who can reach the scheduler"),
        ({"drop": "--tls-key"}, "go together: give all three"),
        ({"mode": 0o644}, "can be read by other users (mode 0644)"),
    ],
)
def test_unsafe_or_incomplete_tls_options_are_usage_errors(
    tls_scheduler: TlsScheduler,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    change: dict[str, Any],
    message: str,
) -> None:
    options = tls_scheduler.options()
    if "scheme" in change:
        options = ["--dask-scheduler", tls_scheduler.address.replace("tls://", "tcp://")]
    if "drop" in change:
        at = options.index(change["drop"])
        del options[at : at + 2]
    if "mode" in change:
        key = tmp_path / "open.key"
        key.write_text(tls_scheduler.key.read_text())
        key.chmod(change["mode"])
        options[options.index("--tls-key") + 1] = str(key)
    assert _sweep(tmp_path / "sweep", *options) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "sweep").exists()
