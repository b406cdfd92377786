import torch

from regmpc.models.normalizer import Normalizer


def test_constant_features_are_left_unscaled_and_denormalize_to_their_mean():
    data = torch.stack([torch.randn(200) * 3 + 1, torch.full((200,), 0.25)], dim=1)
    normalizer = Normalizer(2)
    normalizer.fit(data)
    assert normalizer.std[1] == 0 and normalizer.std[0] > 1
    far = torch.tensor([[5.0, 7.0]])
    # Dividing by 1, not by the (zero) spread: a constant input far from its value stays moderate.
    torch.testing.assert_close(normalizer.normalize(far)[0, 1], torch.tensor(6.75))
    # Whatever a network outputs for a feature that never changed, it maps back to the data's value.
    restored = normalizer.denormalize(torch.tensor([[0.5, 123.0]]))
    torch.testing.assert_close(restored[0, 1], torch.tensor(0.25))
    torch.testing.assert_close(normalizer.denormalize(normalizer.normalize(data))[:, 0], data[:, 0])


def test_loading_recomputes_the_divisor_and_keeps_older_files_behaviour():
    data = torch.stack([torch.randn(100) * 2, torch.zeros(100)], dim=1)
    fitted = Normalizer(2)
    fitted.fit(data)
    loaded = Normalizer(2)
    loaded.load_state_dict(fitted.state_dict())
    assert set(fitted.state_dict()) == {"mean", "std"}  # the divisor is derived, not saved
    x = torch.randn(5, 2) * 10
    torch.testing.assert_close(loaded.normalize(x), fitted.normalize(x))
    # A file from before 0.5 stored std 1 for a constant feature: it loads and denormalises as it did.
    older = Normalizer(2)
    older.load_state_dict({"mean": torch.tensor([0.0, 3.0]), "std": torch.tensor([2.0, 1.0])})
    torch.testing.assert_close(older.denormalize(torch.tensor([[1.0, 1.0]])), torch.tensor([[2.0, 4.0]]))
