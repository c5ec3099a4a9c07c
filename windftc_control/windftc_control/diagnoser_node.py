"""Fault diagnoser: model-based FDI of F5-F8.

Block ``fault_diagnoser`` of diagram ``ch4`` run by the one generic node
(:class:`windftc_interfaces.blocknode.BlockNode`): its parameters are the
block's schema, see ``docs/interfaces.md``.
"""
from windftc_interfaces.blocknode import block_main

main = block_main("ch4", "fault_diagnoser")

if __name__ == "__main__":
    raise SystemExit(main())
