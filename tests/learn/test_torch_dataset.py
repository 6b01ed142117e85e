import numpy as np
import torch
from torch.utils.data import DataLoader

from dexnet.data import FieldSpec, ShardWriter, TrainingDataset
from dexnet.learn.torch_dataset import TorchTrainingDataset


def test_dataloader_yields_the_rows(tmp_path):
    schema = {"depth_images": FieldSpec("float32", (4, 4, 1)), "labels": FieldSpec("uint8", ())}
    writer = ShardWriter(tmp_path, schema, 7, {})
    values = np.arange(20, dtype=np.float32)
    writer.append(
        {
            "depth_images": np.broadcast_to(values[:, None, None, None], (20, 4, 4, 1)),
            "labels": (np.arange(20) % 2).astype(np.uint8),
        }
    )
    writer.close()
    data = TorchTrainingDataset(TrainingDataset(tmp_path), indices=np.array([19, 3, 8]))
    batch = next(iter(DataLoader(data, batch_size=3)))
    assert batch["depth_images"].shape == (3, 4, 4, 1)
    torch.testing.assert_close(batch["depth_images"][:, 0, 0, 0], torch.tensor([19.0, 3.0, 8.0]))
    assert batch["labels"].tolist() == [1, 1, 0]
