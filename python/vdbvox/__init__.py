"""vdbvox — sparse voxel volumes from meshes, point clouds and procedural
shapes; OpenVDB, MX octree and dense backends; CPU and CUDA rendering.

NumPy in and out::

    import vdbvox
    vol = vdbvox.voxelize_file("bunny.ply", res=256, solid=True)
    occupancy = vol.to_dense()            # (X, Y, Z) bool
    image, stats = vdbvox.render(vol, 640, 480, shadows=True)
    vdbvox.write_image("bunny.png", image)
    vol.save("bunny.binvox")

Every long call releases the GIL and stops on Ctrl-C (KeyboardInterrupt).
Errors are ValueError (bad arguments or file content), OSError
(FileNotFoundError for a missing file) and MemoryError (over the memory
budget), with the same sentences as the `vdbvox` command.  docs/PYTHON.md
is the guide.
"""
from ._vdbvox import (
    Volume,
    __version__,
    backends,
    from_coords,
    from_dense,
    generate,
    load,
    memory_limit,
    read_image,
    read_mesh,
    render,
    set_memory_limit,
    voxelize,
    voxelize_file,
    write_image,
)

__all__ = [
    "Volume",
    "__version__",
    "backends",
    "from_coords",
    "from_dense",
    "generate",
    "load",
    "memory_limit",
    "read_image",
    "read_mesh",
    "render",
    "set_memory_limit",
    "voxelize",
    "voxelize_file",
    "write_image",
]
