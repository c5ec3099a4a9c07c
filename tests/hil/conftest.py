import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))


@pytest.fixture(scope="module")
def ros():
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    rclpy.init()
    node = rclpy.create_node("windftc_hil_probe")
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    yield node, ex
    node.destroy_node()
    rclpy.try_shutdown()
