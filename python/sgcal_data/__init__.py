"""Readers for `sgcal dataset` training datasets (numpy + Pillow; OpenImageIO for depth).

    from sgcal_data import SgcalDataset
    ds = SgcalDataset("/data/ds", split="train")
    frame = ds[0]                 # a Frame (dict with attribute access)
    frame.image, frame.mask, frame.keypoints, frame.lines_px

See python/README.md for the fields. The PyTorch wrapper is sgcal_data.torch.SgcalTorchDataset.
"""

from .dataset import SPLITS, Frame, SgcalDataset, read_manifest, read_png, read_truth, read_exr
from .geometry import decode_rle, encode_rle, outline_pixels, outline_points, project
from .checksums import sha256_file, verify_checksums

__all__ = [
    "SgcalDataset", "Frame", "SPLITS", "read_manifest", "read_truth", "read_png", "read_exr",
    "decode_rle", "encode_rle", "project", "outline_points", "outline_pixels",
    "verify_checksums", "sha256_file",
]
__version__ = "1.0"
