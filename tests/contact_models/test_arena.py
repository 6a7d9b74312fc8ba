"""The compact kernel data (contact_models.arena): packing is lossless, every kernel's compiled unpack
rebuilds exactly the tree its pack wrote (same structure, dtypes, shapes and values, array leaves views of
the arena's buffers), and every model's kernel data has the one Numba type the dynamics compiles for."""

import copy
import importlib
import pickle

import numpy as np
import pytest
from numba import typeof

from contact_models.arena import arena
from contact_models.registry import create
from contact_models.testing import circular_rail, circular_wheel

MODELS = {"hertz-simple": "hertz_simple", "kp-fastsim": "kp_fastsim", "mubodyn-like": "mubodyn_like",
          "voco-like": "voco_like"}


def _leaves(t):
    for x in t:
        if isinstance(x, tuple):
            yield from _leaves(x)
        else:
            yield x


def _structure(t):
    return tuple(_structure(x) if isinstance(x, tuple) else None for x in t)


def _assert_same_tree(got, want, bufs):
    assert _structure(got) == _structure(want)
    for g, w in zip(_leaves(got), _leaves(want)):
        if isinstance(w, np.ndarray):
            assert isinstance(g, np.ndarray) and g.dtype == w.dtype and g.shape == w.shape
            np.testing.assert_array_equal(g, w)
            assert np.shares_memory(g, bufs[w.dtype])
        else:
            assert type(g) is type(w) and g == w


def _bufs(packed):
    F, G, I, _ = packed.data
    return {np.dtype(np.float64): F, np.dtype(np.float32): G, np.dtype(np.int64): I}


def test_arena_round_trip_and_views():
    a = np.arange(6.0).reshape(2, 3)
    tree = (np.array([1.5, 2.5]), (a, 3, 0.25, (np.arange(4, dtype=np.int64),)), np.zeros((1, 2, 1, 2, 1)),
            np.array([0.1, 0.2], dtype=np.float32))
    p = arena(tree)
    F, G, I, H = p.data
    _assert_same_tree(p.tree, tree, _bufs(p))
    assert (F.dtype, G.dtype, I.dtype) == (np.float64, np.float32, np.int64) and H.shape[0] == 7
    p.tree[1][0][1, 2] = 7.0            # the host's views are the kernel's memory
    assert F[H[1, 0] + 5] == 7.0
    assert a[1, 2] == 5.0               # and the packed tree was copied, not aliased


@pytest.mark.parametrize("how", ["deepcopy", "pickle"])
def test_copies_keep_the_host_views_on_the_kernel_buffers(how):
    p = arena((np.arange(3.0), (np.zeros((2, 2)), 4)))
    q = copy.deepcopy(p) if how == "deepcopy" else pickle.loads(pickle.dumps(p))
    F, G, I, H = q.data
    assert not np.shares_memory(F, p.data[0])
    _assert_same_tree(q.tree, p.tree, _bufs(q))
    F[H[1, 0]] = 9.0                     # what a kernel writes through data, the host reads through tree
    assert q.tree[1][0][0, 0] == 9.0 and p.tree[1][0][0, 0] == 0.0


@pytest.mark.parametrize("leaf, message", [(np.zeros(2, dtype=np.int32), "float64, float32 or int64"),
                                           (True, "bool"), ("x", "Python numbers"),
                                           (np.zeros((1,) * 6), "at most 5 dimensions")])
def test_arena_refuses_what_it_cannot_hold(leaf, message):
    with pytest.raises(TypeError, match=message):
        arena((np.zeros(1), leaf))


@pytest.fixture(scope="module")
def prepared(tmp_path_factory):
    cache = str(tmp_path_factory.mktemp("voco"))
    wheel, rail = circular_wheel(), circular_rail()
    return {name: create(name, **({"cache_dir": cache} if name == "voco-like" else {})).prepare(wheel, rail)
            for name in MODELS}


@pytest.mark.parametrize("name", sorted(MODELS))
def test_kernel_unpack_rebuilds_the_packed_tree(prepared, name):
    m = prepared[name]
    mod = importlib.import_module(f"contact_models.pipelines.{MODELS[name]}._kernel")
    _assert_same_tree(mod.unpack(m._packed.data), m._packed.tree, _bufs(m._packed))


def test_every_model_has_the_same_kernel_data_type(prepared):
    """The dynamics' compiled callers are specialised on the kernel data's type: one type, one compile."""
    types = {name: typeof(prepared[name].kernel().data) for name in MODELS}
    assert len(set(types.values())) == 1, types
