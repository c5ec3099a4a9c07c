"""A lean single-node spin loop for nodes whose entities are fixed after start-up.

rclpy's ``SingleThreadedExecutor`` rebuilds its wait set and wraps every
callback in a coroutine task on each iteration; at the graph's message rates
that bookkeeping, not the control code, dominates the lockstep step time.
This loop builds the wait set once, then waits, drains every ready
subscription and calls the callbacks directly.  Timers and services
(parameter services included) are served too.  Entities created after
:func:`spin_fast` starts are not seen (timers created in a callback are picked
up at the next rebuild, which happens whenever the node's timer list changes).
"""
from __future__ import annotations

import os
from contextlib import ExitStack

import rclpy

#: rclpy releases whose private wait-set API this loop was written and tested
#: against (Kilted PyPI wheels); any other version uses rclpy's own executor.
TESTED_RCLPY = ("9.1",)


_STOP = [False]


def request_stop() -> None:
    """Ask the spin loop to return at its next wake-up (async-signal safe: sets a flag only).

    A signal handler must not shut the context down itself: it runs between two
    bytecodes of whatever callback is executing, which would then publish on a
    destroyed context (``InvalidHandle``).  The loop returns within its wait
    timeout, and the caller shuts down outside any callback.
    """
    _STOP[0] = True


def stop_requested() -> bool:
    return _STOP[0]


def rclpy_version() -> str:
    try:
        from importlib.metadata import version

        return version("ros-rclpy")
    except Exception:  # a colcon/apt install: ask the package itself
        try:
            from importlib.metadata import version

            return version("rclpy")
        except Exception:
            return "unknown"


def supported(version: str | None = None) -> bool:
    """Whether :func:`spin_fast` may use rclpy internals on this rclpy ``version``."""
    v = version or rclpy_version()
    return any(v == t or v.startswith(t + ".") for t in TESTED_RCLPY)


def spin(node) -> str:
    """Spin ``node`` (or a list of nodes: a container's, all in this one loop) with the lean
    loop when this rclpy is a tested one, else the stock executor.

    ``WINDFTC_EXECUTOR=single`` forces rclpy's ``SingleThreadedExecutor``.
    Returns which loop ran (``fast`` or ``single``), for the node's log.
    """
    if os.environ.get("WINDFTC_EXECUTOR", "fast") == "fast" and supported():
        spin_fast(node)
        return "fast"
    nodes = list(node) if isinstance(node, (list, tuple)) else [node]
    if os.environ.get("WINDFTC_EXECUTOR", "fast") == "fast":
        nodes[0].get_logger().warning(
            f"rclpy {rclpy_version()} is not one the lean spin loop was tested with "
            f"({', '.join(TESTED_RCLPY)}); using rclpy's SingleThreadedExecutor")
    from rclpy.executors import SingleThreadedExecutor

    ex = SingleThreadedExecutor()
    for n in nodes:
        ex.add_node(n)
    try:
        while nodes[0].context.ok() and not _STOP[0]:
            ex.spin_once(timeout_sec=0.1)
    finally:
        for n in nodes:
            ex.remove_node(n)
    return "single"


def spin_fast(node, timeout_sec: float = 0.1) -> None:
    """Spin ``node`` (or a list of nodes sharing one context) until the context shuts down
    (SIGINT/SIGTERM or ``try_shutdown``)."""
    from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy

    nodes = list(node) if isinstance(node, (list, tuple)) else [node]
    ctx = nodes[0].context
    timeout_ns = int(timeout_sec * 1e9)
    while ctx.ok() and not _STOP[0]:
        subs = [s for n in nodes for s in n.subscriptions]
        timers = [t for n in nodes for t in n.timers if not t.is_canceled()]
        services = [s for n in nodes for s in n.services]
        guards = [g for n in nodes for g in n.guards]
        sig = _signature(nodes)
        with ExitStack() as stack:
            for e in (*subs, *timers, *services, *guards):
                stack.enter_context(e.handle)
            stack.enter_context(ctx.handle)
            ws = _rclpy.WaitSet(len(subs), len(guards), len(timers), 0, len(services), 0, ctx.handle)
            by_sub = {s.handle.pointer: s for s in subs}
            by_tmr = {t.handle.pointer: t for t in timers}
            by_srv = {s.handle.pointer: s for s in services}
            while ctx.ok() and not _STOP[0]:
                ws.clear_entities()
                for s in subs:
                    ws.add_subscription(s.handle)
                for t in timers:
                    ws.add_timer(t.handle)
                for s in services:
                    ws.add_service(s.handle)
                for g in guards:
                    ws.add_guard_condition(g.handle)
                ws.wait(timeout_ns)
                if not ctx.ok() or _STOP[0]:
                    return
                for ptr in ws.get_ready_entities("subscription"):
                    s = by_sub[ptr]
                    while True:  # drain: keep lockstep from lagging a sample behind
                        info = s.handle.take_message(s.msg_type, s.raw)
                        if info is None:
                            break
                        s.windftc_info = info[1]  # source/received stamps, for hop timing
                        s.callback(info[0])
                if not ctx.ok():
                    return
                for ptr in ws.get_ready_entities("timer"):
                    t = by_tmr[ptr]
                    if t.handle.is_timer_ready():
                        t.handle.call_timer_with_info()
                        t.callback()
                if not ctx.ok():
                    return
                for ptr in ws.get_ready_entities("service"):
                    srv = by_srv[ptr]
                    req, header = srv.handle.service_take_request(srv.srv_type.Request)
                    if header is not None:
                        srv.send_response(srv.callback(req, srv.srv_type.Response()), header)
                if _signature(nodes) != sig:
                    break  # entities changed: rebuild the wait set


def _signature(nodes):
    # rclpy keeps its entity lists as private lists; lengths (and timer ids,
    # since timers come and go) tell whether the wait set must be rebuilt.
    return tuple((tuple(map(id, n._subscriptions)), tuple(map(id, n._timers)),
                  len(n._services), len(n._guards)) for n in nodes)
