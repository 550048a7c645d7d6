"""`twin keys DIR`: what a deployment across hosts needs to be authenticated, encrypted and authorised.

It makes, in DIR (every secret file mode 0600):

    ca.pem, ca-key.pem          a certificate authority of the deployment's own
    twin.pem, twin-key.pem      the twin's processes' certificate (master, hosts, policy service), for
                                the names and addresses given (default localhost and 127.0.0.1)
    client.pem, client-key.pem  an external client's certificate
    credentials.txt             the Zenoh user-password dictionary: the twin's user and the client's
    twin.json5                  the Zenoh configuration of the twin's processes: TLS with mutual
                                authentication (tls/ endpoints only), user and password, access control
                                (only peers whose certificate is the twin's or the client's may use twin/**
                                keys; Zenoh matches a peer to its access rules by its certificate's common
                                name, which both ends of a link know)
    client.json5                the same for an external client

and the deployment runs as `twin run ... --zenoh-config DIR/twin.json5` (its host processes get the same
file; the master listens on the endpoint given here), and a client opens its session with
DIR/client.json5. Zenoh documents every field (its TLS, user-password and access-control pages).

With router=True (`twin keys DIR --router`) the endpoint is a Zenoh router's (`twin router --zenoh-config
DIR/router.json5`), and it also writes

    router.json5                the router's configuration: it alone listens, with the twin's certificate

while twin.json5 and client.json5 are in mode "client" and only connect to it: the master, hosts started
with `twin host`, the policy service and external clients may then sit on different machines.
"""

from __future__ import annotations

import datetime
import ipaddress
import json
from pathlib import Path

from twin.errors import TwinError
from twin.transport.session import Credentials, write_private

TWIN_USER, CLIENT_USER = "twin", "client"
TWIN_NAME, CLIENT_NAME = "twin", "twin client"  # the certificates' common names, the access rules' subjects
# Every kind of message Zenoh's access control knows (zenoh 1.x AclMessage).
MESSAGES = ["put", "delete", "declare_subscriber", "query", "declare_queryable", "reply", "liveliness_token",
            "declare_liveliness_subscriber", "liveliness_query"]


def _names(hosts: list[str]):
    from cryptography import x509

    names = []
    for host in hosts:
        try:
            names.append(x509.IPAddress(ipaddress.ip_address(host)))
        except ValueError:
            names.append(x509.DNSName(host))
    return names


def _certificate(subject: str, key, issuer_name, issuer_key, hosts: list[str] | None, ca: bool, days: int):
    from cryptography import x509
    from cryptography.hazmat.primitives import hashes
    from cryptography.x509.oid import ExtendedKeyUsageOID, NameOID

    now = datetime.datetime.now(datetime.timezone.utc)
    name = x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, subject)])
    builder = (x509.CertificateBuilder().subject_name(name).issuer_name(issuer_name or name)
               .public_key(key.public_key()).serial_number(x509.random_serial_number())
               .not_valid_before(now - datetime.timedelta(minutes=5))
               .not_valid_after(now + datetime.timedelta(days=days))
               .add_extension(x509.BasicConstraints(ca=ca, path_length=None), critical=True))
    if hosts:
        builder = builder.add_extension(x509.SubjectAlternativeName(_names(hosts)), critical=False)
    if not ca:
        builder = builder.add_extension(x509.ExtendedKeyUsage([ExtendedKeyUsageOID.SERVER_AUTH,
                                                               ExtendedKeyUsageOID.CLIENT_AUTH]), critical=False)
    return builder.sign(issuer_key or key, hashes.SHA256())


def _pem(certificate) -> str:
    from cryptography.hazmat.primitives import serialization

    return certificate.public_bytes(serialization.Encoding.PEM).decode()


def _key_pem(key) -> str:
    from cryptography.hazmat.primitives import serialization

    return key.private_bytes(serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8,
                             serialization.NoEncryption()).decode()


def zenoh_config(folder: Path, certificate: str, user: Credentials, listen: list[str], connect: list[str],
                 allowed: list[str], mode: str = "peer") -> dict:
    """A Zenoh configuration: TLS with mutual authentication, user and password, and access control that
    lets only the peers whose certificates have the common names `allowed` use twin/** keys."""
    tls = {"root_ca_certificate": str(folder / "ca.pem"), "enable_mtls": True, "verify_name_on_connect": True,
           "listen_certificate": str(folder / f"{certificate}.pem"),
           "listen_private_key": str(folder / f"{certificate}-key.pem"),
           "connect_certificate": str(folder / f"{certificate}.pem"),
           "connect_private_key": str(folder / f"{certificate}-key.pem")}
    return {
        "mode": mode,
        "listen": {"endpoints": listen},
        "connect": {"endpoints": connect},
        "scouting": {"multicast": {"enabled": False}, "gossip": {"enabled": False}},
        "transport": {"link": {"protocols": ["tls"], "tls": tls},
                      "auth": {"usrpwd": {**user.to_json(), "dictionary_file": str(folder / "credentials.txt")}}},
        "access_control": {
            "enabled": True, "default_permission": "deny",
            "rules": [{"id": "twin", "permission": "allow", "flows": ["ingress", "egress"], "messages": MESSAGES,
                       "key_exprs": ["twin/**"]}],
            "subjects": [{"id": "twin users", "cert_common_names": allowed}],
            "policies": [{"rules": ["twin"], "subjects": ["twin users"]}],
        },
    }


def make_keys(folder: Path, hosts: list[str], endpoint: str, days: int = 365, router: bool = False) -> dict[str, Path]:
    """Writes the CA, certificates, credentials and Zenoh configurations (see the module docstring) to
    `folder`; endpoint: where the twin's master listens (a tls/ endpoint), or with router=True, the router.
    Returns the files by name."""
    from cryptography.hazmat.primitives.asymmetric import ec

    folder = Path(folder)
    if not endpoint.startswith("tls/"):
        raise TwinError(f"the endpoint must be a tls/ endpoint (e.g. tls/localhost:7447), got {endpoint}")
    if folder.exists() and not folder.is_dir():
        raise TwinError(f"{folder} is a file; twin keys writes into a folder")
    if folder.exists() and any(folder.iterdir()):
        raise TwinError(f"{folder} is not empty; twin keys writes a new set into an empty folder")
    if not 1 <= days <= 36_500:
        raise TwinError(f"--days must be within 1-36500, got {days}")
    for host in hosts:
        if not host.isascii() or not host or any(c.isspace() for c in host):
            raise TwinError(f"--host must be a DNS name or an IP address, got '{host}'")
    folder.mkdir(parents=True, exist_ok=True)
    folder.chmod(0o700)
    ca_key = ec.generate_private_key(ec.SECP256R1())
    ca = _certificate("twin deployment CA", ca_key, None, None, None, True, days)
    _write_public(folder / "ca.pem", _pem(ca))
    write_private(folder / "ca-key.pem", _key_pem(ca_key))
    issue(folder, "twin", TWIN_NAME, hosts, days)
    issue(folder, "client", CLIENT_NAME, hosts, days)
    twin, client = (Credentials(user, Credentials.new().password) for user in (TWIN_USER, CLIENT_USER))
    write_private(folder / "credentials.txt", f"{twin.user}:{twin.password}\n{client.user}:{client.password}\n")
    allowed = [TWIN_NAME, CLIENT_NAME]
    configs = [("twin", "twin", twin, [endpoint], [], "peer"), ("client", "client", client, [], [endpoint], "peer")]
    if router:  # the router listens with the twin's certificate; everyone else connects to it
        configs = [("router", "twin", twin, [endpoint], [], "router"), ("twin", "twin", twin, [], [endpoint], "client"),
                   ("client", "client", client, [], [endpoint], "client")]
    for name, certificate, user, listen, connect, mode in configs:
        write_private(folder / f"{name}.json5", json.dumps(
            zenoh_config(folder, certificate, user, listen, connect, allowed, mode), indent=2) + "\n")
    return {path.name: path for path in sorted(folder.iterdir())}


def issue(folder: Path, name: str, common_name: str, hosts: list[str], days: int = 365) -> Path:
    """Signs a new key pair with the deployment's CA in `folder`: NAME.pem and NAME-key.pem."""
    from cryptography import x509
    from cryptography.hazmat.primitives import serialization
    from cryptography.hazmat.primitives.asymmetric import ec

    folder = Path(folder)
    ca = x509.load_pem_x509_certificate((folder / "ca.pem").read_bytes())
    ca_key = serialization.load_pem_private_key((folder / "ca-key.pem").read_bytes(), password=None)
    key = ec.generate_private_key(ec.SECP256R1())
    _write_public(folder / f"{name}.pem", _pem(_certificate(common_name, key, ca.subject, ca_key, hosts, False, days)))
    return write_private(folder / f"{name}-key.pem", _key_pem(key))


def _write_public(path: Path, text: str) -> None:
    write_private(path, text)
    path.chmod(0o644)  # a certificate is public; keys, credentials and configurations are not
