"""The per-hop floor of this machine: a stock-rclpy ping-pong between two processes.

``windftc bench`` prints each graph's lockstep step time beside ``hops x floor``:
the cost of passing one sample around the diagram's loop if every hop cost what
a bare rclpy round trip costs here, so the distance to the limit is visible on
any machine (issue 17, item 5).

The echo process (``python -m windftc.bench_floor --echo``) answers each
``sensor_msgs/JointState`` of 8 channels on ``/windftc_bench/ping`` with the same
message on ``/windftc_bench/pong``; the measuring process publishes the next
ping only when the previous pong arrived (reliable QoS, depth 10, stock
``SingleThreadedExecutor`` on both sides).  One hop = half a round trip.
"""
from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from typing import Dict, Optional

PING, PONG = "/windftc_bench/ping", "/windftc_bench/pong"


def _msg(k: int):
    from sensor_msgs.msg import JointState

    m = JointState()
    m.header.stamp.sec = k // 100
    m.header.stamp.nanosec = (k % 100) * 10_000_000
    m.name = [f"c{i}" for i in range(8)]
    m.position = [float(k + i) for i in range(8)]
    return m


def _echo() -> int:
    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    from sensor_msgs.msg import JointState

    rclpy.init()
    node = rclpy.create_node("windftc_bench_echo")
    pub = node.create_publisher(JointState, PONG, 10)
    node.create_subscription(JointState, PING, pub.publish, 10)
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    try:
        ex.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


def measure(n: int = 2000, warmup: int = 200, timeout: float = 60.0) -> Dict[str, float]:
    """Round trips between this process and an echo process; returns µs per hop (p50, p99, mean)."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from sensor_msgs.msg import JointState

    echo = subprocess.Popen([sys.executable, "-m", "windftc.bench_floor", "--echo"])
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    try:
        node = rclpy.create_node("windftc_bench_ping", context=ctx)
        got = []
        pub = node.create_publisher(JointState, PING, 10)
        node.create_subscription(JointState, PONG, lambda m: got.append(time.perf_counter()), 10)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(node)
        deadline = time.monotonic() + timeout
        while not (pub.get_subscription_count() and node.count_publishers(PONG)):
            ex.spin_once(timeout_sec=0.05)
            if time.monotonic() > deadline or echo.poll() is not None:
                raise RuntimeError("the echo process did not come up")
        rtt = []
        k = 0
        while len(rtt) < n:
            # publish until answered: the first samples can be lost before both sides matched
            before = len(got)
            t0 = time.perf_counter()
            pub.publish(_msg(k))
            k += 1
            while len(got) == before:
                ex.spin_once(timeout_sec=0.5)
                if time.monotonic() > deadline + n * 0.01:
                    raise RuntimeError("no answer from the echo process")
                if len(got) == before and time.perf_counter() - t0 > 0.5:
                    break  # lost (before matching): send the next one
            if len(got) > before and k > warmup:
                rtt.append(got[-1] - t0)
        hop = sorted(x * 0.5e6 for x in rtt)
        return {"p50": statistics.median(hop), "p99": hop[int(0.99 * (len(hop) - 1))],
                "mean": statistics.fmean(hop), "n": float(len(hop))}
    finally:
        echo.terminate()
        try:
            echo.wait(10)
        except subprocess.TimeoutExpired:
            echo.kill()
        rclpy.shutdown(context=ctx)


def loop_hops(diagram) -> int:
    """Process hops one lockstep sample takes around ``diagram`` with every block in its own
    process: the longest feed-through chain from the plant's output back to its update."""
    depth: Dict[str, int] = {}
    for b in diagram.order():
        producers = [diagram.producer(k).name for k in b.inputs]
        depth[b.name] = 1 + max((depth[p] for p in producers), default=0)
    plant = next(b for b in diagram.blocks if b.update_inputs)
    return max(depth[diagram.producer(k).name] for k in plant.update_inputs)


def _print_row(name: str, value: str, *_: object) -> None:
    print(f"{name:<48} {value}")


def floor_rows(row=_print_row, graph_step_us: Optional[Dict[str, float]] = None,
               n: int = 2000) -> Dict[str, float]:
    """Measure the floor and print it with ``row(name, value)`` (and each graph's step time
    against hops x floor)."""
    from windftc_interfaces.diagram import diagram

    f = measure(n)
    row("rclpy ping-pong floor, 2 processes (per hop)",
        f"p50 {f['p50']:7.1f} us  p99 {f['p99']:7.1f} us  mean {f['mean']:7.1f} us")
    for name, step in (graph_step_us or {}).items():
        hops = loop_hops(diagram(name))
        row(f"{name} graph step vs {hops} hops x floor",
            f"{step:7.0f} us/step vs {hops * f['p50']:7.0f} us ({step / (hops * f['p50']):.1f}x the floor)")
    return f


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m windftc.bench_floor", description=__doc__.splitlines()[0])
    ap.add_argument("--echo", action="store_true", help="run the echo side (used by the measurement)")
    ap.add_argument("-n", type=int, default=2000, help="round trips measured")
    a = ap.parse_args(argv)
    if a.echo:
        return _echo()
    floor_rows(n=a.n)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
