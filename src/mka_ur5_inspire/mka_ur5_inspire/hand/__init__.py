"""Inspire RH56 hand: register map, byte codec, serial/Modbus transports, driver and a
protocol-level simulator. Pure core: no rclpy. Entry point: ``factory.open_hand``.

Modules:

- :mod:`.bus` — What every hand transport offers, and the single worker thread that does all
  bus I/O.
- :mod:`.commands` — Hand commands as named arrays (what a ``sensor_msgs/JointState``
  carries) -> the six actuator values the driver takes, in ``HAND_ACTUATORS`` order.
- :mod:`.config` — ``HandConfig``: every setting of the hand stack (bus, grasp behaviour,
  simulator).
- :mod:`.driver` — ``InspireHand``: the hand API over any transport, with readback-verified
  grasps.
- :mod:`.force_limits` — Per-actuator force ceilings: the safety layer above the register
  codec.
- :mod:`.factory` — ``open_hand(config)``: build the transport named in a ``HandConfig`` and
  wrap it in an ``InspireHand``. Transport ``sim`` starts an in-process virtual hand and
  talks to it over a pty (byte protocol) or loopback Modbus TCP, so the whole stack runs
  without hardware.
- :mod:`.modbus_transport` — Modbus TCP transport for the DFTP/E2 hand variants (pymodbus
  client).
- :mod:`.outcomes` — How a hand motion ended, overall and per finger: the typed results of
  ``InspireHand``.
- :mod:`.protocol` — Inspire RH56 serial frame codec (docs/design.md section 6).
- :mod:`.register_bank` — The Inspire register bank behind a simulated hand's wire servers
  (addressing, storage; the fingers behind it are a subclass's).
- :mod:`.registers` — Inspire RH56 register map (docs/design.md section 6) and the names of
  status and error codes.
- :mod:`.serial_transport` — RS485 serial transport for the Inspire byte protocol (pyserial,
  8N1).
- :mod:`.sim_modbus` — Serves a register bank as a Modbus TCP server (pymodbus) on
  127.0.0.1 only.
- :mod:`.sim_serial` — Serves a :class:`VirtualHand` over a pseudo-terminal with the Inspire
  byte protocol.
- :mod:`.simulator` — A virtual Inspire RH56 hand: register bank, finger motion, contact
  force, stall, faults.
"""
