"""The radio service: the only process that talks to the Crazyflie (cflib), last line of defence.

Modules: ``commands`` (what goes on the wire), ``envelope`` (validation and clamping),
``failsafe`` and ``sender`` (pure logic, time as an argument), ``telemetry`` (log blocks
and merging), ``params`` (allow-list), ``link`` (typed cflib adapter), ``main`` (wiring).
"""
