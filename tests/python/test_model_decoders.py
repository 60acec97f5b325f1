"""Decoder contract: code [B, C] + t [T] or [B, T] -> [B, T, 3 + 6J] in physical units."""

import torch

from inrmotion.model import MLPDecoder, TransformerDecoderModel


def _small_transformer():
    return TransformerDecoderModel(32, 93, d_model=32, layers=2, heads=4, feedforward=64, dropout=0.1, time_dim=32)


def test_mlp_shapes_and_frames_are_independent():
    dec = MLPDecoder(256, 93).eval()
    code = torch.randn(3, 256)
    out = dec(code, torch.arange(7.0))
    assert out.shape == (3, 7, 93)
    # Absolute indices: asking for frames 5 and 6 alone gives the same values as within 0..6.
    part = dec(code, torch.tensor([[5.0, 6.0]] * 3))
    assert part.shape == (3, 2, 93)
    assert torch.allclose(part, out[:, 5:7], atol=1e-5)


def test_first_layer_is_one_linear_over_code_and_time():
    dec = MLPDecoder(8, 9, hidden=(16,), time_dim=4).eval()
    code, t = torch.randn(2, 8), torch.tensor([0.0, 3.0])
    from inrmotion.model import time_embedding

    x = torch.cat([code[:, None, :].expand(2, 2, 8), time_embedding(t, 4)[None].expand(2, 2, 4)], -1)
    ref = dec.head(torch.nn.functional.elu(dec.first(x)))
    assert torch.allclose(dec(code, t), ref * dec.output.scale + dec.output.mean, atol=1e-6)


def test_output_scaling_gives_physical_units():
    dec = MLPDecoder(16, 9, hidden=(8,), time_dim=4).eval()
    mean, scale = torch.linspace(-1, 1, 9), torch.linspace(0.1, 2.0, 9)
    raw = dec(torch.randn(2, 16), torch.arange(3.0))
    dec.output.set_statistics(mean, scale)
    out = dec(torch.randn(2, 16), torch.arange(3.0))
    torch.manual_seed(0)
    assert "output.mean" in dec.state_dict() and "output.scale" in dec.state_dict()
    with torch.no_grad():
        dec.head.weight.zero_()
        dec.head.bias.zero_()
    assert torch.allclose(dec(torch.randn(4, 16), torch.arange(5.0)), mean.expand(4, 5, 9))
    assert raw.shape == out.shape == (2, 3, 9)
    # Time-dependent root statistics: mean + mean_slope·t at the absolute frame index.
    slope = torch.zeros(9)
    slope[2] = 0.5
    dec.output.set_statistics(mean, scale, mean_slope=slope)
    got = dec(torch.randn(1, 16), torch.tensor([0.0, 10.0]))
    assert torch.allclose(got[0, :, 2], mean[2] + slope[2] * torch.tensor([0.0, 10.0]))


def test_transformer_any_frame_count_and_mask_equals_alone():
    torch.manual_seed(0)
    dec = _small_transformer().eval()
    code = torch.randn(2, 32)
    for T in (1, 17, 60, 151):
        assert dec(code, torch.arange(float(T))).shape == (2, T, 93)
    assert dec(code, torch.arange(10.0)[None].expand(2, 10)).shape == (2, 10, 93)
    # A padded batch with a frame mask gives each row what it gets decoded alone at its own length.
    t = torch.arange(12.0)
    mask = torch.tensor([[True] * 12, [True] * 7 + [False] * 5])
    batched = dec(code, t, frame_mask=mask)
    alone = dec(code[1:], torch.arange(7.0))
    assert torch.allclose(batched[1, :7], alone[0], atol=1e-5)
    assert torch.allclose(batched[0], dec(code[:1], t)[0], atol=1e-5)


def test_transformer_paper_size():
    dec = TransformerDecoderModel(256, 93)
    n = sum(p.numel() for p in dec.parameters())
    assert len(dec.decoder.layers) == 8 and dec.decoder.layers[0].linear1.out_features == 1024
    assert 8.0e6 < n < 9.0e6, n  # the paper's ~8.5 M parameters


def test_attention_window_limits_each_frame_to_its_receptive_field():
    """With window w and L layers a frame depends on frames within ±L·w only: decoding a crop that covers
    that field gives the same frame as decoding the whole sequence (what makes short training crops match
    whole-sequence inference)."""
    torch.manual_seed(0)
    dec = TransformerDecoderModel(32, 93, d_model=32, layers=2, heads=4, feedforward=64, dropout=0.0, time_dim=32,
                                  attention_window=3).eval()
    code = torch.randn(2, 32)
    whole = dec(code, torch.arange(40.0))
    crop = dec(code, torch.arange(14.0, 27.0))  # frame 20 ± 2·3 lies inside 14..26
    assert torch.allclose(crop[:, 20 - 14], whole[:, 20], atol=1e-5)
    assert not torch.allclose(crop[:, 0], whole[:, 14], atol=1e-3)  # a crop edge sees less context
    full = TransformerDecoderModel(32, 93, d_model=32, layers=2, heads=4, feedforward=64, dropout=0.0,
                                   time_dim=32).eval()
    full.load_state_dict(dec.state_dict())
    assert not torch.allclose(full(code, torch.arange(14.0, 27.0))[:, 6], full(code, torch.arange(40.0))[:, 20],
                              atol=1e-3)  # without the window every frame sees the whole sequence


def test_attention_window_with_padding_equals_alone_and_stays_finite():
    torch.manual_seed(1)
    dec = TransformerDecoderModel(32, 93, d_model=32, layers=2, heads=4, feedforward=64, dropout=0.0, time_dim=32,
                                  attention_window=2).eval()
    code = torch.randn(2, 32)
    t = torch.arange(30.0)
    mask = torch.tensor([[True] * 30, [True] * 6 + [False] * 24])  # padded frames far beyond every window
    batched = dec(code, t, frame_mask=mask)
    assert torch.isfinite(batched).all()
    assert torch.allclose(batched[1, :6], dec(code[1:], torch.arange(6.0))[0], atol=1e-5)
    assert torch.allclose(batched[0], dec(code[:1], t)[0], atol=1e-5)
    per_row = dec(code, torch.stack([torch.arange(5.0, 15.0), torch.arange(50.0, 60.0)]))  # [B, T] indices
    assert torch.allclose(per_row[1], dec(code[1:], torch.arange(50.0, 60.0))[0], atol=1e-5)


def test_windowed_transformer_exports_to_onnx_with_any_frame_count(tmp_path):
    from inrmotion.export.onnx_export import PARITY_FRAMES, check_parity, export_decoder

    torch.manual_seed(2)
    dec = TransformerDecoderModel(32, 93, d_model=32, layers=2, heads=4, feedforward=64, dropout=0.0, time_dim=32,
                                  attention_window=4).eval()
    export_decoder(dec, tmp_path / "decoder.onnx", 32)
    parity = check_parity(dec, tmp_path / "decoder.onnx", 32)
    assert sorted(parity) == sorted(PARITY_FRAMES)  # T = 1 … 200, one graph with a dynamic frame count
    assert max(parity.values()) < 1e-4, parity
