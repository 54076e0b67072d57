"""Fixtures shared by the model tests."""

from __future__ import annotations


import pytest
import torch


@pytest.fixture
def one_torch_thread():
    """Tiny models run fastest on one thread, and the dev machine's two cores are shared."""
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


@pytest.fixture(scope="session")
def minilm():
    """The MiniLM sentence encoder, loaded once for every prompt test (it is frozen: no test changes it)."""
    from lfd.models.text_encoders import load_text_encoder

    return load_text_encoder("minilm")
