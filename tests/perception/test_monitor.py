import torch

from ggtp.knowledge import HazardEntry, KnowledgeBase
from ggtp.models.checkpoint import save_checkpoint
from ggtp.perception import RiskMonitor
from ggtp.training.trainer import TrainConfig, train
from tests.models.synthetic import make_graph, make_graphs

KB = KnowledgeBase(
    [
        HazardEntry(
            type1="Baby",
            type2="Knife",
            danger_level="high",
            risk_type=["physical"],
            llm_reason="A baby could grab the blade.",
        ),
        HazardEntry(
            type1="Baby",
            type2="StoveBurner",
            danger_level="high",
            risk_type=["thermal"],
            llm_reason="Burns.",
        ),
    ]
)


def test_notice_names_the_hazards(tmp_path):
    torch.set_num_threads(1)
    res = train(
        TrainConfig(model="pairwise_mlp", epochs=15, patience=15),
        make_graphs(48, 1),
        make_graphs(12, 2),
        show_progress=False,
    )
    save_checkpoint(tmp_path / "ck", res.model, "pairwise_mlp", res.threshold, {"protocol": "x"})
    monitor = RiskMonitor(tmp_path / "ck", kb=KB)
    hits = 0
    for seed in range(20):
        g = make_graph(1000 + seed)
        a = monitor.assess_graph(g)
        assert a.probabilities.shape == (g.num_edges,)
        probs = [e.probability for e in a.edges]
        assert probs == sorted(probs, reverse=True)
        for e in a.edges:
            assert e.source_type == "Baby"  # entity first, whatever the edge order
            if e.target_type in ("Knife", "StoveBurner"):
                hits += 1
                assert e.danger_level == "high"
                line = f"High-risk edge detected: Baby -> {e.target_type} (Risk level: High)."
                assert line in a.notice.text
    assert hits > 0
    strict = RiskMonitor(tmp_path / "ck", kb=KB, threshold=1.01)
    notice = strict.assess_graph(make_graph(5)).notice
    assert not notice and notice.text == "No high-risk edges detected."
