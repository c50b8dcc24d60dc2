"""How the kernels compile: their machine code is dropped when a kernel source or the compile options change (numba
checks only a function's own file), and a division by zero follows IEEE 754."""

import math

from gear_env._jit import invalidate_stale_cache, kernel


def test_cache_is_dropped_when_a_kernel_source_changes(tmp_path):
    for package in ("physics", "envs"):
        (tmp_path / package / "__pycache__").mkdir(parents=True)
        (tmp_path / package / "model.py").write_text("x = 1\n")
    cached = [tmp_path / "physics" / "__pycache__" / "model.f-1.py311.nbi", tmp_path / "envs" / "__pycache__" / "a.nbc"]
    keep = tmp_path / "physics" / "__pycache__" / "model.cpython-311.pyc"
    for path in (*cached, keep):
        path.write_bytes(b"code")
    assert invalidate_stale_cache(tmp_path)  # no stamp yet: drop whatever is there
    assert not any(path.exists() for path in cached) and keep.exists()
    for path in cached:
        path.write_bytes(b"code")
    assert not invalidate_stale_cache(tmp_path)  # sources unchanged: the cache stays
    assert all(path.exists() for path in cached)
    (tmp_path / "envs" / "model.py").write_text("x = 2\n")  # a callee's file changes
    assert invalidate_stale_cache(tmp_path)
    assert not any(path.exists() for path in cached)
    for path in cached:
        path.write_bytes(b"code")
    (tmp_path / "_jit.py").write_text("error_model = 'numpy'\n")  # how kernels compile: not in numba's key
    assert invalidate_stale_cache(tmp_path)
    assert not any(path.exists() for path in cached)


@kernel
def _ratio(a, b):
    return a / b


def test_kernels_divide_by_zero_as_ieee_754_does():
    # gear_env._jit.ERROR_MODEL: no ZeroDivisionError check at each division (half the drop derivative's time).
    assert _ratio(1.0, 0.0) == math.inf
    assert _ratio(-1.0, 0.0) == -math.inf
    assert math.isnan(_ratio(0.0, 0.0))
    assert _ratio(1.0, 3.0) == 1.0 / 3.0
