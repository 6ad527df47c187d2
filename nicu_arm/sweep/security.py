"""Who may talk to a sweep's Dask scheduler and workers: TLS with mutual authentication.

A Dask worker runs the Python functions any connected client sends it, and a client unpickles
what the scheduler sends back; so on a shared machine or cluster an unauthenticated scheduler
lets anyone who can reach it run code as the sweep's user. Every Dask connection of a sweep is
therefore ``tls://`` with a certificate on both ends, signed by the sweep's own authority:

* :func:`fresh_credentials` — for ``--cluster slurm|pbs``: a new key and self-signed
  certificate for this sweep only (made by :meth:`distributed.Security.temporary`). The batch
  jobs start later on other nodes, in fresh processes that can read the credentials only from
  a file, so they are written as key files of mode 0600 into a new directory of mode 0700 on
  the shared filesystem (by default inside the study directory); the job scripts carry only
  their paths, and the directory goes when the sweep ends. A key made anew every sweep needs
  no revoking and is worth nothing afterwards.
* :func:`client_security` — for ``--dask-scheduler tls://HOST:PORT``: the files the user made
  (``--tls-ca-file``, ``--tls-cert``, ``--tls-key``), or Dask's own configuration
  (``distributed.comm.tls.*``) when none is given.

Plain ``tcp://`` is used only when asked for with ``--insecure``, with :data:`INSECURE_WARNING`.
Dashboards listen on :data:`DASHBOARD_HOST` only (:func:`dashboard_hint` says how to reach one
over SSH).
"""

from __future__ import annotations

import getpass
import os
import shutil
import socket
import stat
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from nicu_arm.atomic import make_directories
from nicu_arm.errors import EngineError, UsageError

__all__ = [
    "DASHBOARD_HOST",
    "INSECURE_WARNING",
    "client_security",
    "dashboard_hint",
    "fresh_credentials",
    "scheme_of",
]

DASHBOARD_HOST = "127.0.0.1"
"""Where every dashboard listens: only processes on the same machine reach it."""
INSECURE_WARNING = (
    "warning: --insecure: the Dask scheduler and workers use plain tcp:// and ask for no "
    "credentials; anyone who can reach them can run code as you"
)
"""The line printed when a sweep runs without TLS."""
ROLES = ("client", "scheduler", "worker")
"""The roles of a Dask cluster; a sweep's credentials serve all three."""
CREDENTIALS_PREFIX = ".dask-tls-"
"""Name prefix of a sweep's credentials directory (mode 0700), removed when the sweep ends."""


def scheme_of(address: str) -> str:
    """``tls``, ``tcp``, ``inproc``, ... of a Dask address (``tcp`` when none is written)."""
    scheme, sep, _ = address.partition("://")
    return scheme if sep else "tcp"


def _security_class() -> Any:
    """``distributed.Security`` (the caller has checked that Dask is installed)."""
    from distributed import Security

    return Security


def _readable_file(option: str, path: Path) -> str:
    if not path.is_file():
        raise UsageError(f"{option} {path}: no such file")
    return str(path)


def _private_key(path: Path) -> str:
    """``path`` if it is a key file only its owner can read (as ``ssh`` asks of its keys)."""
    _readable_file("--tls-key", path)
    mode = stat.S_IMODE(path.stat().st_mode)
    if mode & 0o077:
        raise UsageError(
            f"--tls-key {path} can be read by other users (mode {mode:04o}); "
            f"make it yours only: chmod 600 {path}"
        )
    return str(path)


def client_security(
    address: str,
    ca_file: Path | None = None,
    cert: Path | None = None,
    key: Path | None = None,
    insecure: bool = False,
) -> Any:
    """The ``distributed.Security`` of a client of the scheduler at ``address``.

    ``tls://`` needs the three files (or none, to use ``distributed.comm.tls.*`` of the Dask
    configuration); any other network scheme needs ``insecure``; ``inproc://`` (this process)
    needs nothing. Returns ``None`` for no TLS. Raises :class:`~nicu_arm.errors.UsageError`
    for options that do not go together, a missing file or a key others can read.
    """
    scheme = scheme_of(address)
    given = [f for f in (ca_file, cert, key) if f is not None]
    if scheme != "tls":
        if given:
            raise UsageError(
                f"--tls-ca-file, --tls-cert and --tls-key are for tls://, not {address}"
            )
        if scheme != "inproc" and not insecure:
            raise UsageError(
                f"{address} is plain {scheme}://: anyone who can reach the scheduler can run "
                "code as you; use tls://HOST:PORT with --tls-ca-file, --tls-cert, --tls-key, "
                "or accept the risk with --insecure"
            )
        return None
    if insecure:
        raise UsageError(f"--insecure contradicts the TLS address {address}")
    security_class = _security_class()
    if not given:
        security = security_class(require_encryption=True)
        if not (security.tls_ca_file and security.tls_client_cert):
            raise UsageError(
                f"{address} needs credentials: --tls-ca-file, --tls-cert and --tls-key (or "
                "distributed.comm.tls.ca-file and .client.cert/.key in the Dask configuration)"
            )
        return security
    if len(given) != 3:
        raise UsageError("--tls-ca-file, --tls-cert and --tls-key go together: give all three")
    assert ca_file is not None and cert is not None and key is not None
    return security_class(
        tls_ca_file=_readable_file("--tls-ca-file", ca_file),
        tls_client_cert=_readable_file("--tls-cert", cert),
        tls_client_key=_private_key(key),
        require_encryption=True,
    )


def _write_private(path: Path, text: str) -> Path:
    """Create ``path`` with mode 0600 (never a file that was there before) holding ``text``."""
    descriptor = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(descriptor, "w", encoding="ascii") as stream:
        stream.write(text)
    return path


@contextmanager
def fresh_credentials(parent: Path) -> Iterator[Any]:
    """A ``distributed.Security`` for every role with a new key and certificate, kept in
    ``ca.pem``, ``cert.pem`` and ``key.pem`` (mode 0600) in a new directory (mode 0700) in
    ``parent``; the directory and what it holds are removed on exit."""
    security_class = _security_class()
    try:
        made = security_class.temporary()
    except ImportError as error:
        raise EngineError(
            f'TLS credentials need the cryptography package: pip install "nicu-arm[cluster]" '
            f"({error})"
        ) from None
    make_directories(parent)
    directory = Path(tempfile.mkdtemp(prefix=CREDENTIALS_PREFIX, dir=parent))  # mode 0700
    try:
        ca = str(_write_private(directory / "ca.pem", made.tls_ca_file))
        cert = str(_write_private(directory / "cert.pem", made.tls_client_cert))
        key = str(_write_private(directory / "key.pem", made.tls_client_key))
        yield security_class(
            require_encryption=True,
            tls_ca_file=ca,
            **{
                f"tls_{role}_{part}": path
                for role in ROLES
                for part, path in (("cert", cert), ("key", key))
            },
        )
    finally:
        shutil.rmtree(directory, ignore_errors=True)


def dashboard_hint(port: int) -> str:
    """The dashboard's address here and the SSH port-forward that reaches it from elsewhere."""
    return (
        f"dashboard: http://{DASHBOARD_HOST}:{port}/status on this machine; from yours: "
        f"ssh -N -L {port}:{DASHBOARD_HOST}:{port} {getpass.getuser()}@{socket.getfqdn()}, "
        f"then open http://localhost:{port}/status"
    )
