"""Offscreen rendering of a MuJoCo camera: RGB, depth and geom segmentation.

One EGL context per process (``MUJOCO_GL=egl`` unless set otherwise) and one
:class:`mujoco.MjrContext` per set of render assets: generated scenes differ only in
primitive geoms, so they share a context and a new scene costs no GPU upload. Shadows
and reflections are off for speed.
"""

from __future__ import annotations

import hashlib
import os

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from numpy.typing import NDArray  # noqa: E402

from primitives.exceptions import HarvestBTError  # noqa: E402


class RenderError(HarvestBTError):
    """A camera could not be rendered (unknown camera, image too large, no GL)."""


_GL: dict[str, object] = {}
_CONTEXTS: dict[str, mujoco.MjrContext] = {}


def _gl_context_class() -> type:
    """The GL context class of ``MUJOCO_GL`` (EGL by default), whatever was imported first.

    ``mujoco.GLContext`` is fixed when ``mujoco`` is first imported; when that happened
    before ``MUJOCO_GL`` was set it is GLFW, which needs a display, so the backend's
    own module is imported here instead.
    """
    backend = os.environ.get("MUJOCO_GL", "egl").lower()
    if backend == "egl":
        from mujoco.egl import GLContext

        return GLContext
    if backend == "osmesa":
        from mujoco.osmesa import GLContext as OSMesaContext

        return OSMesaContext
    return mujoco.GLContext


def _gl_context(width: int, height: int) -> None:
    if "ctx" not in _GL:
        ctx = _gl_context_class()(max(width, 640), max(height, 480))
        ctx.make_current()
        _GL["ctx"] = ctx


def _asset_signature(model: mujoco.MjModel) -> str:
    h = hashlib.sha1()
    for arr in (
        model.tex_data,
        model.tex_width,
        model.tex_height,
        model.mesh_vert,
        model.mesh_face,
        model.hfield_data,
        np.array([model.nskin, model.nflex, model.vis.global_.offwidth]),
        np.array([model.vis.global_.offheight, model.vis.quality.shadowsize]),
    ):
        h.update(np.ascontiguousarray(arr).tobytes())
    return h.hexdigest()


def _mjr_context(model: mujoco.MjModel, samples: int) -> mujoco.MjrContext:
    """The shared render context of a model's assets with ``samples`` multisamples."""
    key = f"{_asset_signature(model)}/{samples}"
    con = _CONTEXTS.get(key)
    if con is None:
        # The context takes its offscreen multisampling from the model when it is made:
        # set it for the making only, the caller's model is left as it was.
        quality = model.vis.quality
        own = quality.offsamples
        quality.offsamples = samples
        try:
            con = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_50)
        finally:
            quality.offsamples = own
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, con)
        _CONTEXTS[key] = con
    return con


class CameraRenderer:
    """Renders one named camera of a model to numpy arrays.

    Args:
        model: The compiled model.
        camera: Camera name.
        width: Image width in [px].
        height: Image height in [px].
        samples: Multisamples of the offscreen buffer (anti-aliasing), 0 .. 16; None:
            the model's ``visual/quality offsamples`` (4 unless set). 0 renders a
            640x480 frame about twice as fast on a CPU (Mesa) renderer.

    Raises:
        RenderError: unknown camera, an image larger than the offscreen buffer, or
            samples out of range.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        camera: str,
        width: int,
        height: int,
        samples: int | None = None,
    ) -> None:
        cam_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
        if cam_id < 0:
            names = [model.camera(i).name for i in range(model.ncam)]
            raise RenderError(f"camera '{camera}' does not exist. Available cameras: {names}")
        off = (model.vis.global_.offwidth, model.vis.global_.offheight)
        if width > off[0] or height > off[1]:
            raise RenderError(
                f"image {width}x{height} exceeds the offscreen buffer {off[0]}x{off[1]} "
                "(visual/global offwidth, offheight)"
            )
        if samples is None:
            samples = int(model.vis.quality.offsamples)
        if not 0 <= samples <= 16:
            raise RenderError(f"samples must be in 0 .. 16 (or None: the model's), got {samples}")
        _gl_context(width, height)
        self.model = model
        self.samples = samples
        self.width = width
        self.height = height
        self.camera_id = cam_id
        self._con = _mjr_context(model, samples)
        self._scene = mujoco.MjvScene(model, maxgeom=max(1000, 2 * model.ngeom))
        self._cam = mujoco.MjvCamera()
        self._cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._cam.fixedcamid = cam_id
        self._pert = mujoco.MjvPerturb()
        self._viewport = mujoco.MjrRect(0, 0, width, height)
        self._rgb = np.zeros((height, width, 3), dtype=np.uint8)
        self._depth = np.zeros((height, width), dtype=np.float32)
        extent = model.stat.extent
        self._near = model.vis.map.znear * extent
        self._far = model.vis.map.zfar * extent

    def _render(self, data: mujoco.MjData, option: mujoco.MjvOption, segment: bool) -> None:
        # Another GL user in the process (a mujoco.Renderer, a viewer) may have made its
        # own context current or bound its framebuffer: make ours current every time,
        # or pixels are read from someone else's buffer.
        _GL["ctx"].make_current()  # type: ignore[attr-defined]
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._con)
        mujoco.mjv_updateScene(
            self.model,
            data,
            option,
            self._pert,
            self._cam,
            mujoco.mjtCatBit.mjCAT_ALL,
            self._scene,
        )
        self._scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
        self._scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
        self._scene.flags[mujoco.mjtRndFlag.mjRND_SKYBOX] = 0
        self._scene.flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = int(segment)
        self._scene.flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = int(segment)
        mujoco.mjr_render(self._viewport, self._scene, self._con)
        mujoco.mjr_readPixels(self._rgb, self._depth, self._viewport, self._con)

    def _linear_depth(self) -> NDArray[np.float32]:
        # In float32 throughout: no float64 temporaries of the whole image.
        near = np.float32(self._near)
        k = np.float32(1.0 - self._near / self._far)
        out = np.multiply(self._depth[::-1], -k)
        out += np.float32(1.0)
        np.divide(near, out, out=out)
        return out

    def rgbd(
        self, data: mujoco.MjData, option: mujoco.MjvOption | None = None
    ) -> tuple[NDArray[np.uint8], NDArray[np.float32]]:
        """Render colour and depth in one pass.

        Returns:
            (rgb uint8 HxWx3, depth float32 HxW along the optical axis in [m]).
        """
        self._render(data, option or mujoco.MjvOption(), segment=False)
        return np.flipud(self._rgb).copy(), self._linear_depth()

    def segmentation(
        self, data: mujoco.MjData, option: mujoco.MjvOption | None = None
    ) -> tuple[NDArray[np.int32], NDArray[np.float32]]:
        """Render geom ids and depth in one pass.

        Returns:
            (geom id int32 HxW, -1 where no geom is seen; depth float32 HxW in [m]).
        """
        self._render(data, option or mujoco.MjvOption(), segment=True)
        rgb = np.flipud(self._rgb).astype(np.int32)
        seg = rgb[..., 0] + (rgb[..., 1] << 8) + (rgb[..., 2] << 16) - 1
        n = self._scene.ngeom
        objid = np.full(n + 1, -1, dtype=np.int32)
        for i in range(n):
            g = self._scene.geoms[i]
            if g.objtype == mujoco.mjtObj.mjOBJ_GEOM:
                objid[i] = g.objid
        seg = np.where((seg >= 0) & (seg < n), seg, n)
        return objid[seg], self._linear_depth()

    def intrinsics(self) -> tuple[float, float, float, float]:
        """Pinhole (fx, fy, cx, cy) in [px] of the rendered image (square pixels)."""
        fovy = np.deg2rad(self.model.cam_fovy[self.camera_id])
        f = 0.5 * self.height / np.tan(0.5 * fovy)
        # Pixel centres at integer coordinates (OpenCV convention).
        return f, f, 0.5 * (self.width - 1), 0.5 * (self.height - 1)

    def cam_to_world(self, data: mujoco.MjData) -> NDArray[np.float64]:
        """4x4 pose of the camera in the world, computer-vision axes (+z forward, +y down)."""
        pose = np.eye(4)
        rot = data.cam_xmat[self.camera_id].reshape(3, 3)
        pose[:3, :3] = rot @ np.diag([1.0, -1.0, -1.0])
        pose[:3, 3] = data.cam_xpos[self.camera_id]
        return pose
