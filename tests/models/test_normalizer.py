import torch

from regmpc.models import DenoisingAutoencoder
from regmpc.models.dynamics import ProbabilisticDynamics
from regmpc.models.normalizer import MIN_INPUT_STD, MIN_STD, Normalizer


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


def test_an_input_that_barely_moved_counts_as_constant_so_a_later_move_stays_moderate():
    # Pusher's object in seed 1's random episode: grazed by the arm, spread 3e-6 m.
    grazed = 0.45 + 3e-6 * torch.randn(150, generator=torch.Generator().manual_seed(0))
    data = torch.stack([torch.randn(150), grazed], dim=1)
    inputs = Normalizer(2, MIN_INPUT_STD)
    inputs.fit(data)
    assert inputs.std[1] == 0 and inputs.std[0] > 0.5
    pushed = torch.tensor([[0.0, 0.50]])  # 5 cm later: about 17 000 of the grazed spreads
    assert inputs.normalize(pushed)[0, 1].abs() < 0.1
    # As a target the same spread is modelled: it only scales the network's output down.
    targets = Normalizer(2)
    targets.fit(data)
    assert 1e-6 < targets.std[1] < 1e-5
    torch.testing.assert_close(targets.denormalize(targets.normalize(data)), data)


def test_a_loaded_file_divides_as_it_was_fitted_whatever_the_threshold_now():
    # 0.5.1 fitted inputs with a threshold of 1e-6, so a spread of 3e-6 was a divisor; a file keeps it.
    saved = {"mean": torch.tensor([0.0, 0.0]), "std": torch.tensor([1.0, 3e-6])}
    loaded = Normalizer(2, MIN_INPUT_STD)
    loaded.load_state_dict(saved)
    torch.testing.assert_close(loaded.normalize(torch.tensor([[1.0, 6e-6]])), torch.tensor([[1.0, 2.0]]))


def test_the_dynamics_model_and_the_regularizer_standardise_their_inputs_with_the_input_threshold():
    model = ProbabilisticDynamics(3, 2, hidden_sizes=(8,))
    regularizer = DenoisingAutoencoder(3, 2, hidden_sizes=(8,))
    assert model.input_normalizer.min_std == MIN_INPUT_STD == regularizer.normalizer.min_std
    assert model.target_normalizer.min_std == MIN_STD < MIN_INPUT_STD
