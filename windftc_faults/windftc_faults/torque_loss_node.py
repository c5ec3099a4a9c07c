"""F2 partial loss of generator torque (chapter 5).

Block ``torque_loss`` of diagram ``ch5`` run by the one generic node
(:class:`windftc_interfaces.blocknode.BlockNode`): its parameters are the
block's schema, see ``docs/interfaces.md``.
"""
from windftc_interfaces.blocknode import block_main

main = block_main("ch5", "torque_loss")

if __name__ == "__main__":
    raise SystemExit(main())
