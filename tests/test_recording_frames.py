"""The viewer's extras: the formation in its own frame, the wind, edges coloured as their plots."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from testbed.api import run as run_scenario
from testbed.config.schema import WindSpec
from testbed.output.recording.colors import edge_colors
from testbed.output.recording.frames import in_formation_frame, wind_at
from testbed.output.recording.reader import read_recording


def test_a_rigidly_moving_shape_is_fixed_in_the_formation_frame() -> None:
    rng = np.random.default_rng(3)
    shape = rng.normal(size=(5, 3)) * 4.0
    R = Rotation.random(20, random_state=4).as_matrix()  # (K, 3, 3)
    c = rng.normal(size=(20, 3)) * 700.0  # far along a long path
    p = np.einsum("kij,nj->kni", R, shape) + c[:, None, :]
    body = in_formation_frame(shape, p)
    np.testing.assert_allclose(body, np.broadcast_to(shape - shape.mean(axis=0), body.shape), atol=1e-9)


def test_a_distortion_stays_in_the_formation_frame_and_a_mirror_is_not_undone() -> None:
    shape = np.array([[0.0, 0, 0], [2, 0, 0], [0, 2, 0], [0, 0, 2]])
    bent = shape + np.array([[0.0, 0, 0], [0.3, 0, 0], [0, 0, 0], [0, 0, 0]])
    body = in_formation_frame(shape, bent[None])[0]
    # the frame removes a rigid motion only: distances between agents are those of the positions
    d = np.linalg.norm(body[:, None] - body[None], axis=-1)
    np.testing.assert_allclose(d, np.linalg.norm(bent[:, None] - bent[None], axis=-1), atol=1e-12)
    mirrored = in_formation_frame(shape, (shape * [1, 1, -1])[None])[0]
    assert np.abs(mirrored - (shape - shape.mean(axis=0))).max() > 0.5  # no reflection hides a mirror image


def test_planar_formations_rotate_in_the_plane() -> None:
    shape = np.array([[0.0, 0], [3, 0], [1, 2]])
    a = 0.7
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    body = in_formation_frame(shape, (shape @ rot.T + [50.0, -20.0])[None])[0]
    np.testing.assert_allclose(body, shape - shape.mean(axis=0), atol=1e-12)


def test_wind_is_the_steady_wind_plus_the_active_gusts() -> None:
    wind = WindSpec(velocity=[1.0, 0, 0], gusts=[{"start": 2.0, "duration": 3.0, "velocity": [0, 6.0, 0]},
                                                 {"start": 4.0, "duration": 1.0, "velocity": [0, 0, -1.0]}])
    t = np.array([0.0, 1.999, 2.0, 4.5, 5.0])
    np.testing.assert_allclose(wind_at(wind, t), [[1, 0, 0], [1, 0, 0], [1, 6, 0], [1, 6, -1], [1, 0, 0]])


@pytest.fixture(scope="module")
def gust(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("gust") / "run"
    return run_scenario("vehicles/gust-indi", overrides=["sim.duration=10", "record.every=25"], out=str(out),
                        force=True).out_dir


def test_recording_of_a_gust_has_edges_in_plot_colours_a_wind_arrow_and_the_formation_frame(gust: Path) -> None:
    d = read_recording(gust / "recording.rrd")
    E = 6
    colors = np.asarray(d.static["world/edges"]["LineStrips3D:colors"], dtype=np.uint32)
    ecol = edge_colors(E).astype(np.uint32)
    np.testing.assert_array_equal(colors, (ecol[:, 0] << 24) | (ecol[:, 1] << 16) | (ecol[:, 2] << 8) | 255)
    t, vectors = d.array("world/wind", "Arrows3D:vectors", 3)
    during = (t >= 2.0) & (t < 8.0)  # the scenario's gust: 6 m/s along x from 2 s to 8 s
    assert during.any() and (~during).any()
    assert np.all(vectors[during, 0] > 0) and np.allclose(vectors[~during], 0.0)
    _, body = d.positions("formation/agents")
    _, world = d.positions("world/agents")
    dist = lambda q: np.linalg.norm(q[:, :, None] - q[:, None], axis=-1)  # noqa: E731
    np.testing.assert_allclose(dist(body), dist(world[: body.shape[0]]), atol=1e-4)
    np.testing.assert_allclose(body.mean(axis=1), 0.0, atol=1e-4)
