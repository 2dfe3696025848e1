"""Authentic commands: the plant takes a command only as the answer of its own ECU to a frame
it sent.

Two checks (the ``authentication`` section of ``config/contract.yaml`` is the contract both
sides follow):

* **the stamp**: a command or an ack must carry the stamp of a frame the plant published; in
  lockstep, of the frame it is waiting on (one command per actuator); in real time, a frame
  newer than the actuator's last command. A command stamped 0, or replayed from another run,
  is refused.
* **the tag**, when the run has a session key: ``header.frame_id`` is the first 16 hex digits
  of HMAC-SHA256(key, "<topic>|<sec>|<nanosec>|<payload>") (<topic>: the name as resolved
  in the nodes' namespace, ``/car1/ecu/ack`` under ``/car1``), the payload being the command
  value's ``float.hex()`` or the ack's "<strategy>:<n>". ``awd run`` draws a fresh key per run
  (``secrets``) and hands it to the ECU in process, or through the environment variable
  ``AWD_SESSION_KEY`` to an ECU process (never as a ROS parameter, which any node of the
  domain may read); ``ros2 run`` nodes take it from the same variable, and without it check
  the stamps only.

This stops what is not the run's ECU: a stray or foreign publisher, another run, a bag being
replayed, a command for a frame already gone. It does not stop a process that can read the
run's memory or environment, does not hide the traffic (no encryption), and does not prevent
flooding. SROS2 (DDS Security) on a full ROS install adds those: certificates per node
(authentication), per-topic publish/subscribe permissions (access control) and encryption.
"""

from __future__ import annotations

import hmac
import os
import secrets

KEY_ENV = "AWD_SESSION_KEY"


def new_key() -> str:
    return secrets.token_hex(16)


def session_key(explicit: str | None) -> bytes:
    """The key given, else ``$AWD_SESSION_KEY``, else none (b"": stamps checked only)."""
    text = explicit if explicit is not None else os.environ.get(KEY_ENV, "")
    return text.encode()


def tag(key: bytes, topic: str, sec: int, nanosec: int, payload: str) -> str:
    return hmac.new(key, f"{topic}|{sec}|{nanosec}|{payload}".encode(),
                    "sha256").hexdigest()[:16]


def authentic(key: bytes, topic: str, sec: int, nanosec: int, payload: str,
              frame_id: str) -> bool:
    """The message's tag is the run's (always true without a key)."""
    return not key or hmac.compare_digest(tag(key, topic, sec, nanosec, payload), frame_id)
