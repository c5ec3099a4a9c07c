"""A lossy relay for the drills: ``python lossy_relay.py IN OUT P`` drops a fraction P.

The tests' name for :mod:`windftc.relay` (seed 11): raw CDR JointState from IN
to OUT, contract QoS; prints ``dropped N of M`` on SIGINT.
"""
import sys

from windftc.relay import main

if __name__ == "__main__":
    sys.exit(main([*sys.argv[1:4], "--seed", "11"]))
