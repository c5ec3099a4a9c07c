"""Fault injector: raw sensors in, faulted sensors + plant fault parameters out.

Live injection: ``start F5 severity=0.5 blade=2`` / ``stop F5`` / ``status`` on
``/windftc/faults/command`` (std_msgs/String).

Block ``fault_injector`` of diagram ``ch4`` run by the one generic node
(:class:`windftc_interfaces.blocknode.BlockNode`): its parameters are the
block's schema, see ``docs/interfaces.md``.
"""
from windftc_interfaces.blocknode import block_main

main = block_main("ch4", "fault_injector")

if __name__ == "__main__":
    raise SystemExit(main())
