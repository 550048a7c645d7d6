"""Publishes the run on Zenoh for anyone to watch: the clock and each participant's outputs per tick."""

from __future__ import annotations

import zenoh

from twin.master import Master, Observer
from twin.transport import protocol


class ZenohPublisher(Observer):
    """topics: participant name -> topic under twin/<id>/ (e.g. "robot" -> "robot/state")."""

    def __init__(self, session: zenoh.Session, twin_id: str, topics: dict[str, str]) -> None:
        self._clock = session.declare_publisher(protocol.topic_key(twin_id, "clock"), encoding=protocol.ENCODING)
        self._topics = {name: session.declare_publisher(protocol.topic_key(twin_id, topic), encoding=protocol.ENCODING)
                        for name, topic in topics.items()}

    def on_start(self, master: Master) -> None:
        self._publish(master)

    def on_tick(self, master: Master, tick: int) -> None:
        self._publish(master)

    def on_stop(self, master: Master) -> None:
        for publisher in [self._clock, *self._topics.values()]:
            publisher.undeclare()

    def _publish(self, master: Master) -> None:
        # Encoded only for a topic someone subscribes to: the JSON of every output every tick was a tenth of
        # a distributed tick, for nobody.
        tick, now = master.tick, master.time
        if self._clock.matching_status.matching:
            self._clock.put(protocol.encode("clock", tick=tick, time=now, step=master.clock.step))
        for name, publisher in self._topics.items():
            if publisher.matching_status.matching:
                publisher.put(protocol.encode("values", participant=name, tick=tick, time=now,
                                              values=master.outputs.get(name, {})))
