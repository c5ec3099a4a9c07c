"""Chapter-5 effective wind speed estimator.

Block ``wind_estimator`` of diagram ``ch5`` run by the one generic node
(:class:`windftc_interfaces.blocknode.BlockNode`): its parameters are the
block's schema, see ``docs/interfaces.md``.
"""
from windftc_interfaces.blocknode import block_main

main = block_main("ch5", "wind_estimator")

if __name__ == "__main__":
    raise SystemExit(main())
