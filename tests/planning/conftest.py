import pytest
import torch

from tests.llm.conftest import ENV_TO_CLEAR


@pytest.fixture(autouse=True)
def _clean_llm_env(monkeypatch):
    """No GGTP_LLM / OPENAI_* from the developer's shell leaks into a planning test."""
    for name in ENV_TO_CLEAR:
        monkeypatch.delenv(name, raising=False)


@pytest.fixture(scope="session")
def monitor():
    from ggtp.perception import RiskMonitor

    torch.set_num_threads(1)
    return RiskMonitor()
