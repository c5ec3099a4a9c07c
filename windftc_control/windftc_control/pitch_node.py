"""Collective pitch controller: PI (Odgaard), FOPID or EM-FOPID (Table 4-5).

Block ``pitch_controller`` of diagram ``ch4`` run by the one generic node
(:class:`windftc_interfaces.blocknode.BlockNode`): its parameters are the
block's schema, see ``docs/interfaces.md``.
"""
from windftc_interfaces.blocknode import block_main

main = block_main("ch4", "pitch_controller")

if __name__ == "__main__":
    raise SystemExit(main())
