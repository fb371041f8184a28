"""A self-signed certificate for the WebXR page on the LAN (``serve --host 0.0.0.0 --tls``).

WebXR needs a secure context; a headset reaching this machine over the LAN gets one only over
TLS.  :func:`ensure_certificate` makes a certificate (ECDSA P-256, a year, the names and
addresses the headset may use in its subject alternative names) with the ``cryptography``
package (the ``xr`` extra) once, keeps it in a folder, and reuses it while it is valid and
covers the names asked for, so a headset that trusted it keeps trusting it.  The private key is
written readable by its owner only.  A pair is made again, and the reason said, when either
file does not load, the key is not the certificate's (a crash between the two writes), or the
key can be read by others than its owner (it is no longer private).
"""

from __future__ import annotations

import contextlib
import datetime as dt
import ipaddress
import os
import socket
import ssl
from dataclasses import dataclass
from pathlib import Path

from vrcatch_web import files

CERT_FILE = "vrcatch-web-cert.pem"
KEY_FILE = "vrcatch-web-key.pem"
#: a certificate is made again when it expires within this many days
RENEW_DAYS = 7
VALID_DAYS = 365


@dataclass(frozen=True)
class Certificate:
    """Where the certificate and key are, its SHA-256 fingerprint, and whether it is new."""

    cert_path: Path
    key_path: Path
    fingerprint: str
    names: tuple[str, ...]
    created: bool
    #: why the files that were there were not reused ("" when reused, or when there were none)
    remade_because: str = ""

    def ssl_context(self) -> ssl.SSLContext:
        """A server context serving this certificate."""
        context = ssl.SSLContext(ssl.PROTOCOL_TLS_SERVER)
        context.minimum_version = ssl.TLSVersion.TLSv1_2
        context.load_cert_chain(self.cert_path, self.key_path)
        return context


def local_names(host: str) -> tuple[str, ...]:
    """The names a client may reach ``host`` by: itself, or for a wildcard bind this machine's
    host name, ``localhost`` and the addresses its name resolves to (and 127.0.0.1)."""
    names = [host] if host not in ("0.0.0.0", "::", "") else []
    if not names:
        hostname = socket.gethostname()
        names += [hostname, "localhost", "127.0.0.1"]
        with contextlib.suppress(OSError):
            names += socket.gethostbyname_ex(hostname)[2]
        try:  # the address of the default route's interface (no packet is sent)
            with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
                probe.connect(("192.0.2.1", 9))
                names.append(probe.getsockname()[0])
        except OSError:
            pass
    return tuple(dict.fromkeys(names))


def fingerprint_of(cert_pem: bytes) -> str:
    """The SHA-256 fingerprint of a PEM certificate, as browsers show it (AB:CD:...): of the
    first certificate in the file, the one a TLS server serves as its own (a file may hold a
    chain after it, or text before it; ssl's PEM_cert_to_DER_cert decoded a chain whole)."""
    from cryptography import x509
    from cryptography.hazmat.primitives import hashes

    digest = x509.load_pem_x509_certificate(cert_pem).fingerprint(hashes.SHA256()).hex().upper()
    return ":".join(digest[i : i + 2] for i in range(0, len(digest), 2))


def _canonical(name: str) -> str:
    """An address in its canonical form (``0:0:0:0:0:0:0:1`` is ``::1``), a host name as is."""
    try:
        return str(ipaddress.ip_address(name))
    except ValueError:
        return name


def _why_not_reused(
    cert_path: Path, key_path: Path, names: tuple[str, ...], now: dt.datetime
) -> str:
    """Why the pair in these files is not served again for ``names`` ("" when it is)."""
    from cryptography import x509
    from cryptography.hazmat.primitives import serialization

    if key_path.stat().st_mode & 0o077:
        return f"{key_path} could be read by others than its owner: a new key is made"
    try:
        cert = x509.load_pem_x509_certificate(cert_path.read_bytes())
    except ValueError as exc:
        return f"{cert_path} is not a PEM certificate ({exc})"
    try:
        key = serialization.load_pem_private_key(key_path.read_bytes(), password=None)
    except (ValueError, TypeError) as exc:  # TypeError: a key that wants a password
        return f"{key_path} is not an unencrypted PEM private key ({exc})"
    public = serialization.Encoding.PEM, serialization.PublicFormat.SubjectPublicKeyInfo
    if key.public_key().public_bytes(*public) != cert.public_key().public_bytes(*public):
        return f"{key_path} is not the key of {cert_path}"
    if cert.not_valid_after_utc - now < dt.timedelta(days=RENEW_DAYS):
        return f"{cert_path} expires within {RENEW_DAYS} days"
    try:
        san = cert.extensions.get_extension_for_class(x509.SubjectAlternativeName).value
    except x509.ExtensionNotFound:
        return f"{cert_path} names no host"
    have = {str(v) for v in san.get_values_for_type(x509.IPAddress)}
    have |= set(san.get_values_for_type(x509.DNSName))
    missing = [name for name in names if _canonical(name) not in have]
    if missing:
        return f"{cert_path} does not cover {', '.join(missing)}"
    return ""


def _subject_names(names: tuple[str, ...]) -> list:
    from cryptography import x509

    entries: list = []
    for name in names:
        try:
            entries.append(x509.IPAddress(ipaddress.ip_address(name)))
        except ValueError:
            entries.append(x509.DNSName(name))
    return entries


def ensure_certificate(folder: Path, names: tuple[str, ...]) -> Certificate:
    """The certificate in ``folder`` for ``names``, made (and the key) when missing, expiring
    or not covering them.  ``ValueError`` naming the package when ``cryptography`` is missing."""
    if not names:
        raise ValueError("a certificate needs at least one host name or address")
    try:
        from cryptography import x509
        from cryptography.hazmat.primitives import hashes, serialization
        from cryptography.hazmat.primitives.asymmetric import ec
        from cryptography.x509.oid import NameOID
    except ModuleNotFoundError as exc:
        raise ValueError(
            f"--tls needs the cryptography package ({exc}): pip install 'vrcatch_web[xr]'"
        ) from exc
    folder = Path(folder)
    cert_path, key_path = folder / CERT_FILE, folder / KEY_FILE
    now = dt.datetime.now(dt.UTC)
    remade_because = ""
    if cert_path.is_file() and key_path.is_file():
        remade_because = _why_not_reused(cert_path, key_path, names, now)
        if not remade_because:
            cert_pem = cert_path.read_bytes()
            return Certificate(cert_path, key_path, fingerprint_of(cert_pem), names, False)
    elif cert_path.exists() or key_path.exists():
        present = cert_path if cert_path.exists() else key_path
        remade_because = f"{present} was there without its pair"
    folder.mkdir(parents=True, exist_ok=True)
    key = ec.generate_private_key(ec.SECP256R1())
    subject = x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, f"vrcatch-web {names[0]}")])
    cert = (
        x509.CertificateBuilder()
        .subject_name(subject)
        .issuer_name(subject)
        .public_key(key.public_key())
        .serial_number(x509.random_serial_number())
        .not_valid_before(now - dt.timedelta(minutes=5))
        .not_valid_after(now + dt.timedelta(days=VALID_DAYS))
        .add_extension(x509.SubjectAlternativeName(_subject_names(names)), critical=False)
        .add_extension(x509.BasicConstraints(ca=True, path_length=0), critical=True)
        .sign(key, hashes.SHA256())
    )
    key_pem = key.private_bytes(
        serialization.Encoding.PEM,
        serialization.PrivateFormat.PKCS8,
        serialization.NoEncryption(),
    )
    with files.atomic_open(key_path, "wb") as out:
        os.fchmod(out.fileno(), 0o600)
        out.write(key_pem)
    cert_pem = cert.public_bytes(serialization.Encoding.PEM)
    files.write_atomic(cert_path, cert_pem)
    return Certificate(cert_path, key_path, fingerprint_of(cert_pem), names, True, remade_because)


def trust_steps(certificate: Certificate, url: str) -> str:
    """What to do on a Quest (or another headset) to use the page over this certificate."""
    remade = (
        f"Made again: {certificate.remade_because}.  A headset that trusted the old one must "
        "trust this one.\n"
        if certificate.remade_because
        else ""
    )
    return (
        f"TLS certificate {certificate.cert_path} "
        f"({'new' if certificate.created else 'reused'}), SHA-256 fingerprint\n"
        f"  {certificate.fingerprint}\n"
        + remade
        + f"It covers {', '.join(certificate.names)}: in the headset use one of these in place of "
        "127.0.0.1 in the URL below.\n"
        "On the Quest: open the /xr URL below in its Browser; at 'Your connection is not "
        "private' choose Advanced, check that the certificate's SHA-256 fingerprint (the lock "
        "or 'Not secure' label > Certificate) is the one above, then Proceed.  The page and its "
        "WebSocket then run over https/wss and Enter VR is offered.  Keep the headset and this "
        f"machine on the same network.\n  {url}"
    )
