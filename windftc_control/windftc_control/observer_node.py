"""Sensor observer: FDI and accommodation of the duplicated sensors (F1-F4).

Block ``sensor_observer`` of diagram ``ch4`` run by the one generic node
(:class:`windftc_interfaces.blocknode.BlockNode`): its parameters are the
block's schema, see ``docs/interfaces.md``.
"""
from windftc_interfaces.blocknode import block_main

main = block_main("ch4", "sensor_observer")

if __name__ == "__main__":
    raise SystemExit(main())
