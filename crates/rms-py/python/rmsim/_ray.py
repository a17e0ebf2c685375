"""Ray, safe by default: a local instance reachable from this machine only, or a cluster
named explicitly.

An unauthenticated Ray node runs whatever is submitted to it, so the local instance
started here

- binds every server to loopback. ``ray.init(_node_ip_address="127.0.0.1")`` alone does
  not do it: Ray replaces a loopback address by the machine's own (its
  ``resolve_ip_for_localhost``) and its gRPC servers then listen on every interface
  (``::``), unless ``RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0`` is set before Ray is imported,
  which keeps the node on 127.0.0.1 (measured with Ray 2.61; see the package README);
- starts no dashboard, hence no job submission API (``include_dashboard=False``);
- uses token authentication (``RAY_AUTH_MODE=token`` unless the caller set a mode);
- sends no usage statistics (``RAY_USAGE_STATS_ENABLED=0``);

and it is checked after start: if any of its processes listens on an address other than
loopback, it is shut down and :class:`NotLoopbackError` raised.
"""

from __future__ import annotations

import ipaddress
import logging
import os
import socket
import sys
from typing import Any, Dict, List, Optional, Tuple

#: Environment for a local instance; set before Ray is imported (Ray reads some of it
#: when it is imported).
LOCAL_ENVIRONMENT = {
    "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER": "0",
    "RAY_USAGE_STATS_ENABLED": "0",
}


class NotLoopbackError(RuntimeError):
    """A local Ray instance listens beyond loopback (it has been shut down)."""


def is_loopback(ip: str) -> bool:
    """Whether ``ip`` is a loopback address (127.0.0.0/8, ::1, or IPv4-mapped 127.x)."""
    try:
        address = ipaddress.ip_address(ip.split("%")[0])
    except ValueError:
        return False
    mapped = getattr(address, "ipv4_mapped", None)
    return address.is_loopback or bool(mapped and mapped.is_loopback)


def listening_sockets(processes) -> List[Tuple[str, str, int, str]]:
    """The listening sockets of ``processes`` (``psutil.Process`` objects): TCP sockets in
    LISTEN and unconnected UDP sockets, as ``(process name, ip, port, kind)``. Processes
    that exit meanwhile are skipped."""
    import psutil

    found = []
    for p in processes:
        try:
            name = p.name()
            connections = p.net_connections(kind="inet")
        except (psutil.NoSuchProcess, psutil.AccessDenied, psutil.ZombieProcess):
            continue
        for c in connections:
            tcp_listen = c.type == socket.SOCK_STREAM and c.status == psutil.CONN_LISTEN
            udp_bound = c.type == socket.SOCK_DGRAM and not c.raddr
            if tcp_listen or udp_bound:
                found.append((name, c.laddr.ip, c.laddr.port, "tcp" if tcp_listen else "udp"))
    return found


def own_processes():
    """This process and every process it started, recursively (a local Ray instance's
    GCS, raylet, agents and workers among them)."""
    import psutil

    me = psutil.Process()
    return [me] + me.children(recursive=True)


def beyond_loopback(processes=None) -> List[Tuple[str, str, int, str]]:
    """The listening sockets of ``processes`` (default: :func:`own_processes`) bound to
    anything but loopback."""
    return [s for s in listening_sockets(processes or own_processes()) if not is_loopback(s[1])]


def start_local(num_cpus: int, runtime_env: Optional[Dict[str, Any]] = None) -> None:
    """Starts a local Ray instance with ``num_cpus`` CPUs on loopback only (see the module
    docs) and checks it (``runtime_env`` is Ray's, passed on); raises :class:`NotLoopbackError` (after shutting it down) if it
    listens anywhere else, or if Ray was imported before the environment could be set."""
    for key, value in LOCAL_ENVIRONMENT.items():
        os.environ[key] = value
    os.environ.setdefault("RAY_AUTH_MODE", "token")
    import ray

    # An address in RAY_ADDRESS would make ray.init join that cluster instead.
    os.environ.pop("RAY_ADDRESS", None)
    ray.init(
        num_cpus=num_cpus,
        runtime_env=runtime_env,
        _node_ip_address="127.0.0.1",
        include_dashboard=False,
        logging_level=logging.WARNING,
        log_to_driver=True,
    )
    node_ip = ray.util.get_node_ip_address()
    exposed = beyond_loopback()
    if not is_loopback(node_ip) or exposed:
        ray.shutdown()
        listed = ", ".join(f"{name} on {ip}:{port}/{kind}" for name, ip, port, kind in exposed)
        raise NotLoopbackError(
            f"the local Ray instance is not confined to loopback (node address {node_ip}; {listed or 'no socket'}"
            " beyond loopback): it has been shut down. Import rmsim's Monte Carlo before Ray, or set"
            " RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0 before Ray is imported."
        )


#: How long a cluster's head node has to accept a connection, s.
CONNECT_TIMEOUT_S = 5.0


#: The scheme of a Ray client address (``ray://HOST:PORT``, the Ray Client server's port).
CLIENT_SCHEME = "ray://"


def reachable(address: str) -> None:
    """Raises :class:`ConnectionError` unless something accepts a TCP connection at
    ``address`` (``HOST:PORT``, or ``ray://HOST:PORT``) within :data:`CONNECT_TIMEOUT_S`: Ray
    itself waits for an absent head node without end, printing a warning every few seconds."""
    if "://" in address and not address.startswith(CLIENT_SCHEME):
        raise ConnectionError(
            f"Ray address `{address}`: a web address (the dashboard's, for `ray job submit`) is not one to run"
            " tasks on: give HOST:PORT of the head node (its GCS), ray://HOST:PORT of its client server, or auto"
        )
    host_port = address[len(CLIENT_SCHEME) :] if address.startswith(CLIENT_SCHEME) else address
    host, sep, port = host_port.rpartition(":")
    if not sep or not host or not port.isdigit():
        raise ConnectionError(
            f"Ray address `{address}`: expected HOST:PORT of the head node, ray://HOST:PORT of its client"
            " server, or auto"
        )
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=CONNECT_TIMEOUT_S).close()
    except OSError as e:
        raise ConnectionError(
            f"Ray address `{address}`: nothing answers there ({e}); start a head node with `ray start --head`"
        ) from e


def connect(address: str, runtime_env: Optional[Dict[str, Any]] = None) -> None:
    """Joins the Ray cluster at ``address`` (``HOST:PORT`` of its head node, ``ray://HOST:PORT``
    of its client server, or ``auto``), with the caller's environment (``RAY_AUTH_MODE=token``
    and the cluster's token for an authenticated cluster) and Ray's ``runtime_env`` (e.g.
    ``{"py_modules": [rmsim.analysis.package_dir()]}`` for nodes without rmsim)."""
    if address != "auto":
        reachable(address)
    host_port = address[len(CLIENT_SCHEME) :] if address.startswith(CLIENT_SCHEME) else address
    host = host_port.rsplit(":", 1)[0].strip("[]")
    if host == "localhost" or is_loopback(host):
        # A head node on this machine's loopback: keep Ray from swapping 127.0.0.1 for the
        # machine's address (as for the local instance).
        os.environ.update(LOCAL_ENVIRONMENT)
    import ray

    ray.init(address=address, runtime_env=runtime_env, logging_level=logging.WARNING)
    if "RAY_AUTH_MODE" not in os.environ:
        print(
            "rmsim: note: RAY_AUTH_MODE is not set; a cluster without token authentication runs whatever"
            " anyone who reaches it submits (see the README's cluster recipe)",
            file=sys.stderr,
        )
