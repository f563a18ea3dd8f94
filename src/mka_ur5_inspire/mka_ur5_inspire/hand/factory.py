"""``open_hand(config)``: build the transport named in a ``HandConfig`` and wrap it in an
``InspireHand``. Transport ``sim`` starts an in-process virtual hand and talks to it over
a pty (byte protocol) or loopback Modbus TCP, so the whole stack runs without hardware."""
from __future__ import annotations

from .bus import TransportError
from .config import HandConfig
from .driver import HandResult, HandStatus, InspireHand
from .modbus_transport import ModbusSettings, ModbusTransport
from .serial_transport import SerialSettings, SerialTransport
from .simulator import FaultInjector, SimConfig, VirtualHand

__all__ = ["HandConfig", "HandResult", "HandStatus", "InspireHand", "SimulatedHand",
           "TransportError", "open_hand", "sim_config_from"]


class SimulatedHand:
    """The virtual hand behind transport ``sim``: ``hand`` (physics, registers),
    ``faults`` (wire fault injection) and ``server`` (pty or Modbus server)."""

    def __init__(self, config: HandConfig) -> None:
        self.hand = VirtualHand(sim_config_from(config))
        self.faults = FaultInjector()
        if config.sim_protocol == "modbus":
            from .sim_modbus import ModbusHandServer
            self.server = ModbusHandServer(self.hand, self.faults)
        else:
            from .sim_serial import PtyHandServer
            self.server = PtyHandServer(self.hand, self.faults)

    def close(self) -> None:
        """Stop the server thread and release the pty/socket."""
        self.server.close()


def sim_config_from(config: HandConfig) -> SimConfig:
    """The virtual hand settings named ``sim_*`` in ``config``."""
    return SimConfig(hand_id=config.hand_id, max_rate=config.sim_max_rate,
                     object_positions=config.sim_object_positions,
                     contact_stiffness=config.sim_contact_stiffness,
                     jam_positions=config.sim_jam_positions, stall_after_s=config.sim_stall_after_s)


def open_hand(config: HandConfig | None = None) -> InspireHand:
    """Connect to the hand described by ``config``; raises ``TransportError`` if the port
    cannot be opened. Call ``InspireHand.close()`` to release it."""
    config = config or HandConfig()
    if config.transport == "serial":
        return InspireHand(SerialTransport(_serial_settings(config, config.port)), config)
    if config.transport == "modbus":
        return InspireHand(ModbusTransport(_modbus_settings(config, config.host, config.tcp_port)), config)
    simulation = SimulatedHand(config)
    try:
        if config.sim_protocol == "modbus":
            transport = ModbusTransport(_modbus_settings(config, "127.0.0.1", simulation.server.port))
        else:
            transport = SerialTransport(_serial_settings(config, simulation.server.port))
    except Exception:
        simulation.close()
        raise
    return InspireHand(transport, config, simulation=simulation, on_close=[simulation.close])


def _serial_settings(config: HandConfig, port: str) -> SerialSettings:
    return SerialSettings(port=port, baud=config.baud, hand_id=config.hand_id,
                          timeout_s=config.timeout_s, retries=config.retries)


def _modbus_settings(config: HandConfig, host: str, port: int) -> ModbusSettings:
    return ModbusSettings(host=host, port=port, hand_id=config.hand_id, timeout_s=config.timeout_s,
                          retries=config.retries)
