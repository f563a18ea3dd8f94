"""Inspire RH56 hand: register map, byte codec, serial/Modbus transports, driver and a
protocol-level simulator. Pure core: no rclpy. Entry point: ``factory.open_hand``."""
