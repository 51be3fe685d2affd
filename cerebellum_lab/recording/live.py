"""Watch a run while it goes: the log's topics, live, on Foxglove's WebSocket protocol (``live.enabled=true``).

A :class:`LiveView` is a ``foxglove-sdk`` WebSocket server (``foxglove.start_server``, subprotocol
``foxglove.sdk.v1``) in its own SDK context; :class:`~cerebellum_lab.recording.McapRecorder` given one
mirrors every channel it registers and every message it writes there, with the same schema, encoding and
bytes, so Foxglove's "Open connection → Foxglove WebSocket" shows what ``log.mcap`` will hold, and the shipped
layout works on it as on the file. The file is written exactly as without a live view: the mirror only
reads what the recorder writes.

Messages carry the simulated log time, as in the file. The URDF (``/robot_description``) is logged once, at the
start, before any viewer can have connected, so it is kept and sent again to each viewer that subscribes to it
(as ROS latches it). One server serves a whole process (every phase of a paper experiment): the run's
recorders come and go, the server stays until the process ends or :meth:`LiveView.close`.
"""

from __future__ import annotations

import errno
import socket
import threading
from typing import Any

from cerebellum_lab.errors import ConfigError

#: Topics whose last message a viewer that subscribes later is sent again (logged once, at the start).
LATCHED = ("/robot_description",)


def check_bindable(host: Any, port: Any) -> None:
    """``live.host`` and ``live.port`` as the server will bind them: one line naming the key before any file is
    written (a port in use, a host that is not this machine's)."""
    if not isinstance(host, str) or not host.strip():
        raise ConfigError("live.host", host, "must be a host name or address of this machine (127.0.0.1)")
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
        raise ConfigError("live.port", port, "must be a TCP port in [0, 65535] (0: any free port, printed)")
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except (OSError, UnicodeError) as error:
        raise ConfigError("live.host", host, f"does not resolve ({error}); give an address of this machine") from None
    family, kind, proto, _, address = infos[0]
    probe = socket.socket(family, kind, proto)
    try:
        # as the SDK's server binds (a port whose last connections wait in TIME_WAIT after a run is free)
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        probe.bind(address)
    except OSError as error:
        if error.errno == errno.EADDRINUSE:
            raise ConfigError("live.port", port, "is in use; give another port, or 0 for any free one") from None
        raise ConfigError("live.host", host, f"cannot be bound ({error.strerror}): not an address of this "
                          "machine") from None
    finally:
        probe.close()


def _latch_class() -> type:
    """The server's listener class, made on first use (foxglove is imported only when a live view starts)."""
    import foxglove

    class Latch(foxglove.ServerListener):  # the SDK's listener protocol: its other callbacks do nothing
        """The server's listener: sends a latched topic's kept message again to a viewer that subscribes."""

        def __init__(self) -> None:
            self.kept: dict[int, tuple[Any, bytes, int]] = {}  # live channel id → (channel, data, log time)
            self.lock = threading.Lock()

        def on_subscribe(self, client: Any, channel: Any) -> None:
            with self.lock:
                kept = self.kept.get(channel.id)
            if kept is not None:
                live_channel, data, ns = kept
                live_channel.log(data, log_time=ns)

    return Latch


class LiveView:
    """A Foxglove WebSocket server for the process's runs (module doc)."""

    def __init__(self, host: str = "127.0.0.1", port: int = 8765) -> None:
        import foxglove

        self._foxglove = foxglove
        self.context = foxglove.Context()
        self._latch = _latch_class()()
        self.server = foxglove.start_server(name="cerebellum_lab", host=host, port=port, context=self.context,
                                            server_listener=self._latch)
        self.host, self.requested_port = host, port
        self.announced = False  # whether its address has been printed (once per process)

    @property
    def port(self) -> int:
        return int(self.server.port)

    @property
    def url(self) -> str:
        return f"ws://{self.host}:{self.port}"

    def channel(self, topic: str, schema_name: str, schema_encoding: str, schema_data: bytes,
                message_encoding: str, metadata: dict[str, str] | None = None) -> LiveChannel:
        fox = self._foxglove
        schema = fox.Schema(name=schema_name, encoding=schema_encoding, data=schema_data)
        channel = fox.Channel(topic, schema=schema, message_encoding=message_encoding, context=self.context,
                              metadata=dict(metadata or {}))
        return LiveChannel(channel, self._latch if topic in LATCHED else None)

    def close(self) -> None:
        self.server.stop()


class LiveChannel:
    """One topic on the live server: the recorder's bytes, as they are written."""

    def __init__(self, channel: Any, latch: Any) -> None:
        self.channel, self.latch = channel, latch

    def log(self, data: bytes, ns: int) -> None:
        if self.latch is not None:
            with self.latch.lock:
                self.latch.kept[self.channel.id()] = (self.channel, data, ns)
        if self.channel.has_sinks():  # no viewer subscribed: nothing to send
            self.channel.log(data, log_time=ns)

    def close(self) -> None:
        if self.latch is not None:
            with self.latch.lock:
                self.latch.kept.pop(self.channel.id(), None)
        self.channel.close()


_SHARED: LiveView | None = None


def running_view() -> LiveView | None:
    """The process's live server, if one was started."""
    return _SHARED


def shared_live_view(host: str, port: int) -> LiveView:
    """The process's live server (started on first use, then shared by every recorder of the process)."""
    global _SHARED
    if _SHARED is None:
        _SHARED = LiveView(host, port)
    elif (_SHARED.host, _SHARED.requested_port) != (host, port):
        raise ConfigError("live.port", port, f"this process already serves its live view at {_SHARED.url}; one "
                          "server per process (a sweep of live.host or live.port runs them one per job)")
    return _SHARED


__all__ = ["LATCHED", "LiveChannel", "LiveView", "check_bindable", "running_view", "shared_live_view"]
