"""Pictures: `tk.render` (a pose, ghosts, frames), the scenario videos framed on the motion, the backend choice, the
one-line `RenderError`, mediapy's ffmpeg, and videos written whole or not at all.

The framing measure (issue 13): the bounding box of the pixels where an image differs from the empty-scene render
of the same camera (the robot's geoms hidden, everything else drawn) covers ≥ 40 % of the frame's width or
height. "Differ" means by more than `LEVELS` of 255 in some channel: a few isolated pixels of the floor
differ by a level or two between two renders that hold different geometry (llvmpipe's rasterisation), the
robot by tens to hundreds.
"""

from __future__ import annotations

import os
from pathlib import Path

import mediapy
import numpy as np
import pytest

import toolkit as tk
from toolkit import scenario as sc
from toolkit.scenario.build import build_controller, build_models, build_trajectory
from toolkit.sim.render import RenderError, robot_camera
from toolkit.sim.rollout import rollout
from toolkit.sim.video import RunVideo, frame_indices, write_run_video, write_video

from conftest import fresh_python, load_quiet

LEVELS = 10
ROOT = Path(__file__).resolve().parent.parent


def covered(image: np.ndarray, empty: np.ndarray) -> tuple[float, float]:
    """(width, height) fractions of the bounding box of the pixels where `image` differs from `empty`."""
    ys, xs = np.nonzero(np.abs(image.astype(int) - empty).max(axis=2) > LEVELS)
    if xs.size == 0:
        return 0.0, 0.0
    return (xs.max() - xs.min() + 1) / image.shape[1], (ys.max() - ys.min() + 1) / image.shape[0]


def test_render_puma560_is_an_image_with_the_robot_filling_it():
    model = load_quiet("puma560")
    q = np.array([0.3, 0.6, -0.4, 0.5, 0.6, 0.2])
    image = tk.render(model, q)
    assert image.shape == (480, 640, 3) and image.dtype == np.uint8
    camera = robot_camera(model, q)
    assert np.array_equal(tk.render(model, q, camera=camera), image)        # the camera measured is render's own
    seen = tk.render(model, q, camera=camera, shadows=False)               # the arm alone (its shadow off)
    empty = tk.render(model, np.empty((0, model.n)), camera=camera, shadows=False)
    width, height = covered(seen, empty)
    assert max(width, height) >= 0.4, (width, height)
    assert max(width, height) <= 0.95                                      # framed with a margin, not cut


def test_render_draws_every_ik_branch_as_a_ghost_and_the_frames():
    model = load_quiet("ur5")
    branches = tk.analytic_ik(model, tk.forward_kinematics(model, [0.3, -1.2, 1.2, -1.5, -1.5, 0.0]))
    assert len(branches) >= 4
    ghosts = tk.render(model, branches, width=320, height=240)
    one = tk.render(model, branches[0], width=320, height=240, camera=robot_camera(model, branches, width=320,
                                                                                 height=240))
    assert ghosts.shape == (240, 320, 3) and not np.array_equal(ghosts, one)
    plain = tk.render(model, branches[0], width=320, height=240)
    framed = tk.render(model, branches[0], width=320, height=240, frames=True)

    def red(image):                                                         # the x rods (and the tool marker)
        return int(((image[..., 0].astype(int) - image[..., 1] - image[..., 2]) > 100).sum())

    assert red(framed) > red(plain) + 100


@pytest.mark.parametrize("q, message", [
    (np.zeros(5), r"q must have shape \(6,\) or \(N, 6\), got \(5,\)"),
    (np.full(6, np.nan), "q must be finite"),
    (np.empty((0, 6)), "needs a camera"),
])
def test_bad_render_input_is_a_clear_error(q, message):
    with pytest.raises(ValueError, match=message):
        tk.render(load_quiet("ur5"), q)


def test_bad_image_size_is_a_clear_error():
    with pytest.raises(ValueError, match=r"image size must be two integers in \[16, 4096\] pixels, got 10 × 480"):
        tk.render(load_quiet("ur5"), np.zeros(6), width=10)


@pytest.fixture(scope="module")
def middle_frames() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Middle video frame of three scenarios, with and without the robot (same camera, same overlay).

    Each run is the scenario's own closed loop (plant, controller, reference) at 100 Hz instead of 1 kHz, so that
    it takes a fraction of a second: the framing depends only on where the arm goes, and computed torque
    tracks the same path at either rate; only the middle frame is drawn.
    """
    frames = {}
    for name in ("ur5_quintic", "panda_via_points", "arm5_cartesian_line"):
        scenario = sc.load_scenario(sc.SCENARIOS_DIR / f"{name}.toml")
        models = build_models(scenario)
        traj = build_trajectory(scenario, models.controller)
        run = rollout(models.plant, build_controller(scenario, models.controller), traj, rate=100.0)
        width, height = scenario.outputs["size"]
        with RunVideo(models.plant, run, fps=scenario.outputs["fps"], width=width, height=height,
                      title=scenario.name) as video:
            middle = len(video) // 2
            frames[name] = video.frame(middle), video.frame(middle, robot=False)
    return frames


@pytest.mark.parametrize("name", ["ur5_quintic", "panda_via_points", "arm5_cartesian_line"])
def test_the_video_is_framed_on_the_motion(middle_frames, name):
    image, empty = middle_frames[name]
    assert image.shape == (480, 640, 3)                                     # the scenarios' 640×480
    width, height = covered(image, empty)
    assert max(width, height) >= 0.4, (name, width, height)


def test_scenarios_write_640_by_480_at_30_fps():
    for path in sc.scenario_paths():
        outputs = sc.load_scenario(path).outputs
        if outputs.get("video", True):
            assert outputs.get("size") == [640, 480] and outputs.get("fps") == 30.0, path.name


def _quick_run(q1: float = 0.4, rate: float = 100.0):
    model = load_quiet("ur5")
    q0 = np.array([0.0, -1.5, 1.5, -1.5, -1.5, 0.0])
    traj = tk.trajectory.quintic(q0, q0 + q1, 0.5)
    return model, rollout(model, tk.sim.computed_torque(model), traj, rate=rate)


def test_frames_sample_the_run_at_the_video_rate():
    model, run = _quick_run(rate=1000.0)                                    # 500 samples, t = 0 … 0.499 s
    indices = frame_indices(run, 30.0)
    assert indices.tolist() == [round(f / 30 * 1000) for f in range(15)]   # t = f / 30 ≤ 0.499 s
    with pytest.raises(ValueError, match="fps must be a number > 0"):
        frame_indices(run, 0.0)


def test_the_overlay_the_payload_and_the_ghost_are_drawn():
    model, run = _quick_run()
    with RunVideo(model, run, width=320, height=240) as bare, \
            RunVideo(model, run, width=320, height=240, title="quick", payload_mass=2.0) as dressed, \
            RunVideo(model, run, width=320, height=240, ghost=True) as ghosted:
        a, b, g = bare.frame(5), dressed.frame(5), ghosted.frame(5)
    assert not np.array_equal(a, g)                                         # the see-through arm at q_ref
    assert not np.array_equal(a[:30, :100], b[:30, :100])                  # the title at the top left

    def blue(image):                                                        # the payload cube is blue
        return int(((image[..., 2].astype(int) - image[..., 0]) > 80).sum())

    assert blue(b) > blue(a) + 100


def test_a_video_is_written_whole_or_not_at_all(tmp_path):
    model, run = _quick_run()
    path = write_run_video(tmp_path / "v.mp4", model, run, size=(320, 240))
    video = mediapy.read_video(str(path))
    assert video.shape == (15, 240, 320, 3) and video.metadata.fps == 30.0
    before = path.read_bytes()

    def failing():
        yield np.zeros((240, 320, 3), np.uint8)
        raise RuntimeError("renderer died")

    with pytest.raises(RuntimeError, match="renderer died"):
        write_video(path, failing(), 30.0)
    assert path.read_bytes() == before and sorted(p.name for p in tmp_path.iterdir()) == ["v.mp4"]


def test_no_display_for_glfw_is_one_clear_render_error(tmp_path, monkeypatch):
    monkeypatch.setenv("MUJOCO_GL", "glfw")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    model, run = _quick_run()
    with pytest.raises(RenderError, match=r"^MUJOCO_GL=glfw: GLFW needs a display .*\(headless: use egl or osmesa\)$"):
        write_run_video(tmp_path / "v.mp4", model, run)
    assert not list(tmp_path.iterdir())
    monkeypatch.setenv("MUJOCO_GL", "vulkan")
    with pytest.raises(RenderError, match="MUJOCO_GL='vulkan' is not a backend MuJoCo knows"):
        tk.render(model, np.zeros(6))


def test_an_unset_mujoco_gl_picks_a_working_backend_and_mediapy_finds_ffmpeg(tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    env["PYTHONPATH"] = str(ROOT)
    code = f"""
import os, sys, numpy as np
import toolkit as tk
assert "mujoco" not in sys.modules and "mediapy" not in sys.modules, "import toolkit stays light"
image = tk.render(tk.load_model("planar2r"), [0.3, 0.6], width=64, height=48)
import mediapy
mediapy.write_video({str(tmp_path / 'v.mp4')!r}, np.repeat(image[None], 3, axis=0), fps=10)
print(os.environ["MUJOCO_GL"], image.shape, mediapy.read_video({str(tmp_path / 'v.mp4')!r}).shape)
"""
    backend, *shapes = fresh_python(code, env).split(maxsplit=1)
    assert backend in ("egl", "osmesa", "glfw")
    assert shapes == ["(48, 64, 3) (3, 48, 64, 3)"]


def test_toolkit_render_ik_render_and_workspace_write_pngs(tmp_path, capsys):
    from toolkit import cli

    pose = tmp_path / "pose.png"
    assert cli.main(["render", "ur5", "--q", "0", "-90", "90", "-90", "-90", "0", "--deg", "--out", str(pose)]) == 0
    assert mediapy.read_image(pose).shape == (480, 640, 3)
    branches = tmp_path / "branches.png"
    assert cli.main(["ik", "ur5", "--pose", "0.4", "0.2", "0.3", "3.14159", "0", "0", "--render", str(branches)]) == 0
    assert "the analytic branches, numbered as above" in capsys.readouterr().out
    assert mediapy.read_image(branches).shape == (480, 640, 3)
    ws = tmp_path / "ws.png"
    assert cli.main(["workspace", "planar2r", "--out", str(ws), "--samples", "5000"]) == 0
    assert mediapy.read_image(ws).shape[2] in (3, 4)
    assert cli.main(["render", "ur5", "--out", str(tmp_path / "pose.jpg")]) == 1
    assert cli.main(["render", "ur5", "--q", "0", "0", "--out", str(tmp_path / "bad.png")]) == 1
    err = capsys.readouterr().err.splitlines()
    assert err == ["toolkit render: error: the picture is a PNG: give a path ending in .png, got "
                   f"'{tmp_path / 'pose.jpg'}'", "toolkit render: error: --q number 1 needs 6 values for ur5, got 2"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["branches.png", "pose.png", "ws.png"]


def test_the_workspace_marks_where_the_position_jacobian_loses_rank():
    from toolkit.sim.workspace import workspace_samples

    data = workspace_samples(load_quiet("planar2r"), 20_000, seed=1)
    on_elbow = data["elbow"] < 1e-3                                         # elbow stretched or folded (m)
    assert on_elbow.sum() > 5
    assert data["sigma"][on_elbow].max() < 0.02 * data["sigma"].max()      # there J_v has (nearly) lost rank
    with pytest.raises(ValueError, match="samples must be an integer ≥ 1000, got 10"):
        workspace_samples(load_quiet("planar2r"), 10)
