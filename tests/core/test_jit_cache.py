"""The per-machine compiled cache (issue 19 item 5): keyed by what shapes machine code, reused warm."""
from windftc_interfaces import jit


def _tree(tmp_path):
    for rel, text in (("windftc_plant/aero.py", "C1 = 0.5\n"),
                      ("windftc_interfaces/fused.py", "# gen\n")):
        f = tmp_path / rel
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_text(text)
    return [("windftc_plant", tmp_path / "windftc_plant"),
            ("windftc_interfaces", tmp_path / "windftc_interfaces")]


def test_digest_follows_kernels_and_generator_not_the_command_layer(tmp_path, monkeypatch):
    # the command layer (cli, reports, bench) is not hashed: editing it keeps the cache
    assert {name for name, _ in jit._package_dirs()} == set(jit.KERNEL_PACKAGES)
    dirs = _tree(tmp_path)
    monkeypatch.setattr(jit, "_package_dirs", lambda: iter(dirs))
    d0 = jit.source_digest()
    (tmp_path / "windftc_interfaces/fused.py").write_text("# generator edited\n")
    d1 = jit.source_digest()
    assert d1 != d0
    (tmp_path / "windftc_plant/aero.py").write_text("C1 = 0.6\n")
    assert jit.source_digest() not in (d0, d1)


def test_second_process_starts_warm(tmp_path):
    """Cold then warm first run of the chapter-6 diagram in fresh interpreters, one cache."""
    from windftc.bench_throughput import cold_start

    res = cold_start("thesis_ch6_ase")
    assert res["cold"]["diagram"] == res["warm"]["diagram"] == "ch6"
    # warm: the loop is loaded, not compiled (it is 2-3 orders of magnitude cheaper)
    assert res["warm"]["loop"] < 0.1 * res["cold"]["loop"], res
