"""Zenoh transport: the protocol, sessions, remote participants and their host processes."""
