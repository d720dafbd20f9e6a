import pytest
import torch


@pytest.fixture(scope="session")
def monitor():
    from ggtp.perception import RiskMonitor

    torch.set_num_threads(1)
    return RiskMonitor()
