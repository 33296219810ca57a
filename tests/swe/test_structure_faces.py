"""The wall faces of rasterised structures: one pass over the grid, each structure's faces."""

from __future__ import annotations

import numpy as np

from flotsim.swe.structures import structure_faces


def _faces_one_label_at_a_time(labels: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Reference by definition: a face is structure ``k``'s wall when one side is ``k``, the
    other fluid (0), and it is not on the domain boundary; flat padded indices, row-major."""
    ny, nx = labels.shape
    shape = (ny + 2, nx + 2)
    xs, ys = [], []
    for j in range(ny):
        for i in range(1, nx):  # x face between (j, i-1) and (j, i): padded (j+1, i+1)
            a, b = labels[j, i - 1], labels[j, i]
            if {a, b} == {0, k}:
                xs.append(np.ravel_multi_index((j + 1, i + 1), shape))
    for j in range(1, ny):
        for i in range(nx):  # y face between (j-1, i) and (j, i): padded (j+1, i+1)
            a, b = labels[j - 1, i], labels[j, i]
            if {a, b} == {0, k}:
                ys.append(np.ravel_multi_index((j + 1, i + 1), shape))
    return np.array(xs, dtype=np.intp), np.array(ys, dtype=np.intp)


def test_faces_of_many_structures_are_those_of_each_by_definition():
    """Random blocks, some touching each other (no wall between them), one on the domain
    boundary (no wall there) and one label overwritten entirely (no faces)."""
    rng = np.random.default_rng(7)
    labels = np.zeros((40, 55), dtype=np.int32)
    for k in range(1, 26):
        j, i = rng.integers(0, 36), rng.integers(0, 50)
        labels[j:j + rng.integers(1, 6), i:i + rng.integers(1, 6)] = k
    labels[0:4, 0:3] = 26  # on the south-west corner
    labels[20:24, 30:33] = 27
    labels[20:24, 33:36] = 28  # beside 27
    labels[labels == 5] = 6  # label 5 is gone
    faces = structure_faces(labels)
    assert len(faces.x_faces) == len(faces.y_faces) == 28
    for k in range(1, 29):
        xs, ys = _faces_one_label_at_a_time(labels, k)
        np.testing.assert_array_equal(faces.x_faces[k - 1], xs)
        np.testing.assert_array_equal(faces.y_faces[k - 1], ys)
    assert faces.x_faces[4].size == 0 and faces.y_faces[4].size == 0
    assert sum(f.size for f in faces.x_faces + faces.y_faces) > 100


def test_no_structures_no_faces():
    faces = structure_faces(np.zeros((5, 6), dtype=np.int32))
    assert faces.x_faces == [] and faces.y_faces == []
