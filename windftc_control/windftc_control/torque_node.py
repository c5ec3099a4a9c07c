"""Generator torque controller: K_opt*omega^2 (region II), P_r/omega (region III).

Block ``torque_controller`` of diagram ``ch4`` run by the one generic node
(:class:`windftc_interfaces.blocknode.BlockNode`): its parameters are the
block's schema, see ``docs/interfaces.md``.
"""
from windftc_interfaces.blocknode import block_main

main = block_main("ch4", "torque_controller")

if __name__ == "__main__":
    raise SystemExit(main())
