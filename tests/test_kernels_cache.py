"""Numba's cache is dropped whenever a source it may have compiled in changed (numba itself only
notices a change of a kernel's own file)."""

from drake_cable.kernels.cache import KERNELS, STAMP_FILE, drop_stale_cache, sources_hash


def _package(root, name, files):
    folder = root / name
    (folder / "__pycache__").mkdir(parents=True)
    for file, text in files.items():
        (folder / file).write_text(text)
    return folder


def _cached(folder, *names):
    for name in names:
        (folder / "__pycache__" / name).write_bytes(b"compiled")


def test_the_cache_is_kept_while_the_sources_are_the_same_and_dropped_when_one_changes(tmp_path):
    kernels = _package(tmp_path, "kernels", {"a.py": "x = 1\n", "b.py": "y = 2\n"})
    assert drop_stale_cache(kernels, ())  # no stamp yet: nothing to trust
    _cached(kernels, "a.f-1.py311.nbi", "a.f-1.py311.1.nbc")
    assert not drop_stale_cache(kernels, ())  # the same sources: kept
    assert len(list((kernels / "__pycache__").glob("*.nb?"))) == 2
    (kernels / "b.py").write_text("y = 3\n")  # a kernel the cached one may call
    assert drop_stale_cache(kernels, ())
    assert list((kernels / "__pycache__").glob("*.nb?")) == []
    assert (kernels / "__pycache__" / STAMP_FILE).read_text() == sources_hash([kernels])
    (kernels / "__pycache__" / "other.cpython-311.pyc").write_bytes(b"")  # not numba's: untouched
    (kernels / "c.py").write_text("")
    drop_stale_cache(kernels, ())
    assert (kernels / "__pycache__" / "other.cpython-311.pyc").exists()


def test_a_dependent_package_drops_its_cache_when_the_kernels_change(tmp_path):
    kernels = _package(tmp_path, "kernels", {"k.py": "def f(): pass\n"})
    emulator = _package(tmp_path, "emulator", {"physics.py": "from kernels.k import f\n"})
    drop_stale_cache(emulator, (kernels,))
    _cached(emulator, "physics.step-60.py311.nbi")
    assert not drop_stale_cache(emulator, (kernels,))
    (kernels / "k.py").write_text("def f(): return 1\n")  # only the called kernel's file changed
    assert drop_stale_cache(emulator, (kernels,))
    assert list((emulator / "__pycache__").glob("*.nbi")) == []


def test_the_installed_packages_carry_their_stamp():
    import drake_cable.emulator  # noqa: F401  (its import checks its cache)

    stamp = KERNELS / "__pycache__" / STAMP_FILE
    assert stamp.read_text() == sources_hash([KERNELS])
    emulator = KERNELS.parent / "emulator"
    assert (emulator / "__pycache__" / STAMP_FILE).read_text() == sources_hash([emulator, KERNELS])
