"""F3 rotor-current sensor faults (chapter 6).

Block ``dfig_fault_injector`` of diagram ``ch6`` run by the one generic node
(:class:`windftc_interfaces.blocknode.BlockNode`): its parameters are the
block's schema, see ``docs/interfaces.md``.
"""
from windftc_interfaces.blocknode import block_main

main = block_main("ch6", "dfig_fault_injector")

if __name__ == "__main__":
    raise SystemExit(main())
