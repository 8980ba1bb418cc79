"""PyTorch wrapper of SgcalDataset: `from sgcal_data.torch import SgcalTorchDataset`.

(This module is sgcal_data.torch; inside it `import torch` is the absolute import of PyTorch, so the
name does not shadow it. Do not put python/sgcal_data itself on sys.path.)
"""

import numpy as np
import torch
import torch.utils.data

from .dataset import SgcalDataset

__all__ = ["SgcalTorchDataset"]


class SgcalTorchDataset(torch.utils.data.Dataset):
    """Frames of an sgcal dataset as dicts of tensors (default-collatable when all frames share a size).

    Each item:
      image        float32 1xHxW, the stored values / (2^bits - 1), in [0, 1]
      mask         int64 HxW, leg index 1..6 at the pixel centre, 0 elsewhere
      depth        float32 1xHxW metres along camera z, 0 background (only with load_depth=True)
      keypoints    (6, 2, 3) [u, v, visibility] of joints A and B per leg (COCO: 2 visible, 1 hidden, 0 out)
      lines_px     (6, 2, 3) outline lines a u + b v + c = 0 of the undistorted image, NaN where null
      segments_px  (6, 2, 2, 2) image of the observed section's ends per outline line, NaN where null
      axis_u, axis_m (6, 3) the leg axis as a Pluecker line in the camera frame (m = A x u)
      in_view      bool (6,)
      K (3, 3), distortion (5,), T_camera_base (4, 4), T_base_effector (4, 4)
      bits         int64, index int64 (the frame's dataset index), position int64 (in this split), id str
    Geometry is geometry_dtype (float64 by default: the truth as written; pass torch.float32 for training).
    `transform`, if given, is called on the item dict and its result returned.
    """

    def __init__(self, root, split=None, load_depth=False, geometry_dtype=torch.float64, transform=None):
        self.frames = SgcalDataset(root, split=split, load_depth=load_depth)
        self.load_depth = bool(load_depth)
        self.geometry_dtype = geometry_dtype
        self.transform = transform

    def __len__(self):
        return len(self.frames)

    def __getitem__(self, n):
        f = self.frames[n]
        g = self.geometry_dtype
        scale = float((1 << f["bits"]) - 1)
        image = torch.from_numpy(f["image"].astype(np.float32) / np.float32(scale)).unsqueeze(0)
        item = {
            "image": image,
            "mask": torch.from_numpy(f["mask"].astype(np.int64)),
            "keypoints": torch.as_tensor(f["keypoints"], dtype=g),
            "lines_px": torch.as_tensor(f["lines_px"], dtype=g),
            "segments_px": torch.as_tensor(f["segments_px"], dtype=g),
            "axis_u": torch.as_tensor(f["axis_u"], dtype=g),
            "axis_m": torch.as_tensor(f["axis_m"], dtype=g),
            "in_view": torch.as_tensor(f["in_view"], dtype=torch.bool),
            "K": torch.as_tensor(f["K"], dtype=g),
            "distortion": torch.as_tensor(f["distortion"], dtype=g),
            "T_camera_base": torch.as_tensor(f["T_camera_base"], dtype=g),
            "T_base_effector": torch.as_tensor(f["T_base_effector"], dtype=g),
            "bits": torch.tensor(f["bits"], dtype=torch.int64),
            "index": torch.tensor(f["index"], dtype=torch.int64),
            "position": torch.tensor(f["position"], dtype=torch.int64),
            "id": f["id"],
        }
        if self.load_depth:
            item["depth"] = torch.from_numpy(f["depth"]).unsqueeze(0)
        return self.transform(item) if self.transform is not None else item
