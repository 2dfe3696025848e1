"""A Foxglove WebSocket server carrying a run's messages, as the bag records them
(``awd run --foxglove``): a live view in the Foxglove app without a ROS install.

The server speaks the Foxglove WebSocket protocol (foxglove-sdk; its subprotocol
``foxglove.sdk.v1`` is ``foxglove.websocket.v1`` renamed, the same messages, so a viewer must
know the new name: the Foxglove app does, and Lichtblick's recent releases): one channel per
recorded topic, ``cdr``-encoded, its schema the ``ros2msg`` definition the bag's MCAP holds
(rosbags' typestore writes both), every message logged with its log time = its stamp (sim
time, ns). The server declares the ``time`` capability and
broadcasts the sim time, so the app's clock is the run's, as with a bag. It binds 127.0.0.1
unless told otherwise: the run's data stays on this machine.

Pacing: a direct run goes at many times real time, faster than a viewer (or the server's
per-client backlog) follows, so :meth:`FoxgloveView.write` holds each message until
``(log time − first log time) / rate`` wall seconds after the first (``rate`` None: not paced,
for the realtime transport that runs on the wall clock already).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Mapping
from typing import Any

import foxglove
from foxglove.websocket import Capability
from rosbags.typesys import Stores, get_typestore

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8765


class PortInUseError(OSError):
    """The server's port is taken."""


class _Subscriptions:
    """The server's listener (foxglove ServerListener): set once a viewer subscribes."""

    def __init__(self) -> None:
        self.any = threading.Event()

    def on_subscribe(self, client: Any, channel: Any) -> None:
        self.any.set()

    def on_unsubscribe(self, client: Any, channel: Any) -> None:
        """A viewer leaving changes nothing (the SDK calls this on every disconnect, and
        reports a listener without it as a failed callback)."""


class FoxgloveView:
    """A Foxglove WebSocket server on ``host:port`` with a context of its own (no other
    channel of the process reaches it); a :class:`awd_plant.ros.recorder.MessageSink`."""

    def __init__(self, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT,
                 rate: float | None = 1.0, topics: Mapping[str, str] | None = None) -> None:
        """``topics`` ({name: ROS 2 type}): channels advertised from the start, so a viewer
        can subscribe before the run adds them. They are made before the server starts: a
        client connecting while the server takes a new channel may be told of it before the
        server knows it (the SDK then refuses the subscription as to an unknown channel)."""
        self.rate = rate
        self._context = foxglove.Context()
        self._listener = _Subscriptions()
        self._channels: dict[str, foxglove.Channel] = {}
        ts = get_typestore(Stores.ROS2_JAZZY)
        for name, msgtype in (topics or {}).items():
            self.add_topic(name, msgtype, ts.generate_msgdef(msgtype, ros_version=2)[0])
        try:
            self._server = foxglove.start_server(
                name="awd", host=host, port=port, context=self._context,
                server_listener=self._listener, capabilities=[Capability.Time])
        except RuntimeError as exc:
            if "in use" in str(exc):
                raise PortInUseError(f"port {port} is in use") from None
            raise
        self.host, self.port = host, self._server.port
        self._start: tuple[int, float] | None = None  # (first log time ns, its wall time s)
        self._now = -1  # the last sim time broadcast, ns

    @property
    def url(self) -> str:
        host = f"[{self.host}]" if ":" in self.host else self.host  # IPv6: RFC 3986
        return f"ws://{host}:{self.port}"

    def add_topic(self, topic: str, msgtype: str, msgdef: str) -> None:
        if topic not in self._channels:
            schema = foxglove.Schema(name=msgtype, encoding="ros2msg", data=msgdef.encode())
            self._channels[topic] = foxglove.Channel(topic, message_encoding="cdr",
                                                     schema=schema, context=self._context)

    def write(self, topic: str, data: bytes, log_time: int) -> None:
        self._pace(log_time)
        if log_time > self._now:
            self._now = log_time
            self._server.broadcast_time(log_time)
        self._channels[topic].log(data, log_time=log_time)

    def _pace(self, log_time: int) -> None:
        if self.rate is None:
            return
        if self._start is None:
            self._start = (log_time, time.monotonic())
            return
        due = self._start[1] + (log_time - self._start[0]) * 1e-9 / self.rate
        delay = due - time.monotonic()
        if delay > 0.0:
            time.sleep(delay)

    def wait_for_viewer(self, poll: float = 0.2) -> None:
        """Block until a viewer has subscribed to a channel (Ctrl-C interrupts: short waits,
        so the signal handler runs)."""
        while not self._listener.any.wait(poll):
            pass

    def close(self) -> None:
        self._server.stop()
