// The navigation agents on synthetic tensors: shapes and masks of every token group and output,
// the global action space of STP, WIN + VLN-BERT's multiplication by the map probability, and
// WIN + STP's map reaching the decision.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "winnav/core/Error.h"
#include "winnav/models/NavAgent.h"

namespace winnav::models {
namespace {

constexpr int64_t kDim = 12, kB = 2, kCands = 3, kO = 1 + kCands + 36, kTokens = 7;

NavAgentOptions tinyOptions(AgentKind kind) {
  NavAgentOptions o = NavAgentOptions::small(kind, kDim);
  o.text.vocabSize = 50;
  o.text.hidden = 32;
  o.text.heads = 4;
  o.text.intermediate = 64;
  o.text.layers = 1;
  o.crossLayers = 1;
  return o;
}

NavStepInput input(const NavAgentOptions& o, int64_t t) {
  NavStepInput in;
  in.obsFeat = torch::rand({kB, kO, kDim});
  in.obsAngle = torch::rand({kB, kO, 4});
  in.obsType = torch::full({kB, kO}, static_cast<int64_t>(kTokOther), torch::kInt64);
  in.obsType.select(1, 0).fill_(static_cast<int64_t>(kTokStop));
  in.obsType.narrow(1, 1, kCands).fill_(static_cast<int64_t>(kTokCandidate));
  in.obsPos = torch::randn({kB, kO, 3});
  in.obsMask = torch::ones({kB, kO}, torch::kBool);
  in.obsAction = torch::zeros({kB, kO}, torch::kBool);
  in.obsAction.narrow(1, 0, 1 + kCands).fill_(true);
  in.obsAction[1][kCands] = false;  // item 1 has one candidate fewer
  in.obsMask[1][kCands] = false;
  in.histFeat = torch::rand({kB, kDim});
  in.histAngle = torch::rand({kB, 4});
  in.histPos = torch::randn({kB, 3});
  in.step = torch::full({kB}, t, torch::kInt64);
  in.histValid = torch::ones({kB, t + 1}, torch::kBool);
  in.histAdjacency = torch::eye(t + 1, torch::kBool).unsqueeze(0).expand({kB, t + 1, t + 1}).clone();
  in.histAction = torch::ones({kB, t + 1}, torch::kBool);
  in.histAction.select(1, t).fill_(false);  // the node the agent stands on
  in.sceneMap = torch::rand({kB, o.sceneCells(), o.sceneMapDim()});
  in.viewRoom = torch::rand({kB, kO, o.viewRoomDim()});
  in.roomPrior = torch::ones({kB, kO});
  in.histPrior = torch::ones({kB, t + 1});
  return in;
}

torch::Tensor randomIds() { return torch::randint(1, 50, {kB, kTokens}, torch::kInt64); }
torch::Tensor fullMask() { return torch::ones({kB, kTokens}, torch::kBool); }

NavState startState(NavAgent& net) { return net->start(randomIds(), fullMask()); }

// A network built under `seed`, in eval mode (no dropout).
NavAgent evalNet(const NavAgentOptions& o, uint64_t seed) {
  torch::manual_seed(seed);
  NavAgent net(o);
  net->eval();
  return net;
}

TEST(NavAgent, ParsesKindsAndRejectsUnknownOnes) {
  for (const char* name : {"vlnbert", "win-vlnbert", "tdstp", "win-stp"}) {
    EXPECT_STREQ(agentKindName(parseAgentKind(name)), name);
  }
  EXPECT_THROW(parseAgentKind("seq2seq"), Error);
  EXPECT_TRUE(usesLocality(AgentKind::kWinStp) && usesLocality(AgentKind::kWinVlnBert));
  EXPECT_FALSE(usesLocality(AgentKind::kTdStp) || usesLocality(AgentKind::kVlnBert));
  NavAgentOptions bad = tinyOptions(AgentKind::kTdStp);
  bad.sceneGrid = 4;
  EXPECT_THROW(bad.validate(), Error);
}

TEST(NavAgent, ScenePositionsAreTheWorldAlignedGridAroundTheStart) {
  torch::manual_seed(0);
  NavAgent net(tinyOptions(AgentKind::kTdStp));
  const torch::Tensor p = net->scenePositions();
  ASSERT_EQ(p.sizes(), (c10::IntArrayRef{25, 3}));
  EXPECT_FLOAT_EQ(p[0][0].item<float>(), -12.0f);
  EXPECT_FLOAT_EQ(p[0][1].item<float>(), -12.0f);
  EXPECT_FLOAT_EQ(p[12][0].item<float>(), 0.0f);  // the centre cell is the start
  EXPECT_FLOAT_EQ(p[13][1].item<float>(), 6.0f);  // index i·G + j: j moves along y
  EXPECT_FLOAT_EQ(p[24][0].item<float>(), 12.0f);
}

TEST(NavAgent, StpTokenGroupsGrowWithHistoryAndMaskImpossibleActions) {
  for (AgentKind kind : {AgentKind::kTdStp, AgentKind::kWinStp}) {
    torch::manual_seed(1);
    const NavAgentOptions o = tinyOptions(kind);
    NavAgent net(o);
    net->eval();
    NavState s = startState(net);
    ASSERT_EQ(s.history.size(1), 0);
    ASSERT_EQ(s.scene.sizes(), (c10::IntArrayRef{kB, 25, 32}));
    for (int64_t t = 0; t < 3; ++t) {
      const NavStepOutput out = net->step(input(o, t), s);
      EXPECT_EQ(out.historyTokens, t + 1);
      ASSERT_EQ(out.logits.sizes(), (c10::IntArrayRef{kB, t + 1 + kO}));
      EXPECT_EQ(out.value.sizes(), (c10::IntArrayRef{kB}));
      EXPECT_EQ(out.targetLogits.sizes(), (c10::IntArrayRef{kB, 25}));
      EXPECT_EQ(s.history.sizes(), (c10::IntArrayRef{kB, t + 1, 32}));
      // The current node, the other views and the missing candidate are impossible actions.
      EXPECT_EQ(out.logits[0][t].item<double>(), kMaskedLogit);
      EXPECT_EQ(out.logits[0][t + 1 + 1 + kCands].item<double>(), kMaskedLogit);  // first other view
      EXPECT_EQ(out.logits[1][t + 1 + kCands].item<double>(), kMaskedLogit);
      EXPECT_GT(out.logits[0][t + 1].item<double>(), kMaskedLogit / 2);  // stop
      EXPECT_GT(out.logits[0][t + 1 + kCands].item<double>(), kMaskedLogit / 2);
      for (int64_t k = 0; k < t; ++k) EXPECT_GT(out.logits[0][k].item<double>(), kMaskedLogit / 2) << k;
      EXPECT_TRUE(torch::isfinite(out.logits).all().item<bool>());
    }
  }
}

TEST(NavAgent, StpRejectsAHistoryMaskOfTheWrongLength) {
  torch::manual_seed(1);
  const NavAgentOptions o = tinyOptions(AgentKind::kTdStp);
  NavAgent net(o);
  NavState s = startState(net);
  NavStepInput in = input(o, 0);
  in.histValid = torch::ones({kB, 2}, torch::kBool);
  try {
    net->step(in, s);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("histValid"), std::string::npos) << e.what();
  }
}

TEST(NavAgent, VlnBertScoresObservationSlotsOnlyAndUpdatesItsState) {
  torch::manual_seed(2);
  const NavAgentOptions o = tinyOptions(AgentKind::kVlnBert);
  NavAgent net(o);
  net->eval();
  NavState s = startState(net);
  const torch::Tensor before = s.state.clone();
  const NavStepOutput out = net->step(input(o, 0), s);
  EXPECT_EQ(out.historyTokens, 0);
  ASSERT_EQ(out.logits.sizes(), (c10::IntArrayRef{kB, kO}));
  EXPECT_FALSE(out.targetLogits.defined());
  EXPECT_EQ(out.logits[0][1 + kCands].item<double>(), kMaskedLogit);
  EXPECT_FALSE(torch::allclose(before, s.state));
}

TEST(NavAgent, WinAgentsMultiplyActionProbabilitiesByTheMapProbability) {
  for (AgentKind kind : {AgentKind::kWinVlnBert, AgentKind::kWinStp}) {
    const NavAgentOptions o = tinyOptions(kind);
    NavAgent net = evalNet(o, 3);
    torch::NoGradGuard noGrad;
    const torch::Tensor ids = randomIds(), mask = fullMask();
    torch::manual_seed(4);
    const int64_t t = 2;  // STP: three history tokens at the last step, two of them jumps
    std::vector<NavStepInput> steps;
    for (int64_t k = 0; k <= t; ++k) steps.push_back(input(o, k));
    const auto lastLogits = [&](const NavStepInput& last) {
      NavState s = net->start(ids, mask);
      for (int64_t k = 0; k < t; ++k) net->step(steps[static_cast<size_t>(k)], s);
      return net->step(last, s).logits;
    };
    NavStepInput in = steps.back();
    const torch::Tensor plain = lastLogits(in);
    in.roomPrior = torch::rand({kB, kO});
    in.histPrior = torch::rand({kB, t + 1});
    const torch::Tensor weighted = lastLogits(in);
    // p'(a) ∝ p(a)·(ε + q(a)): the log-probability ratio of two actions shifts by the log ratio
    // of their (ε + q). STP's logits are [history | observation]; slot 0 of observation is stop.
    const int64_t hist = kind == AgentKind::kWinStp ? t + 1 : 0;
    const torch::Tensor q = hist > 0 ? torch::cat({in.histPrior, in.roomPrior}, 1) : in.roomPrior;
    const double eps = o.roomPriorEps;
    std::vector<int64_t> actions;
    for (int64_t a = 0; a < t && hist > 0; ++a) actions.push_back(a);  // jumps back
    for (int64_t a = 1; a <= kCands; ++a) actions.push_back(hist + a);  // candidates
    for (int64_t a : actions) {
      const int64_t stop = hist;
      const double shift =
          (weighted[0][a] - weighted[0][stop]).item<double>() - (plain[0][a] - plain[0][stop]).item<double>();
      const double expected = std::log(eps + q[0][a].item<double>()) - std::log(eps + q[0][stop].item<double>());
      EXPECT_NEAR(shift, expected, 1e-4) << agentKindName(kind) << " action " << a;
    }
  }
}

TEST(NavAgent, WinStpDecisionDependsOnTheSceneMapAndTdStpHasNone) {
  for (AgentKind kind : {AgentKind::kWinStp, AgentKind::kTdStp}) {
    const NavAgentOptions o = tinyOptions(kind);
    NavAgent net = evalNet(o, 5);
    torch::NoGradGuard noGrad;
    const torch::Tensor ids = randomIds(), mask = fullMask();
    NavStepInput in = input(o, 0);
    NavState s1 = net->start(ids, mask);
    const torch::Tensor a = net->step(in, s1).logits;
    in.sceneMap = torch::rand_like(in.sceneMap);
    NavState s2 = net->start(ids, mask);
    const torch::Tensor b = net->step(in, s2).logits;
    if (kind == AgentKind::kWinStp) {
      EXPECT_FALSE(torch::allclose(a, b)) << "the map does not reach the action logits";
    } else {
      EXPECT_TRUE(torch::equal(a, b));
    }
  }
}

// Everything a decision gives back, for comparing two ways of computing it.
std::vector<torch::Tensor> outputs(const NavStepOutput& out, const NavState& s) {
  std::vector<torch::Tensor> r{out.logits, out.value};
  if (out.targetLogits.defined()) r.push_back(out.targetLogits);
  for (const torch::Tensor& t : {s.history, s.historyCls, s.scene, s.state}) {
    if (t.defined()) r.push_back(t);
  }
  return r;
}

void expectSame(const std::vector<torch::Tensor>& a, const std::vector<torch::Tensor>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].sizes(), b[i].sizes()) << what << " output " << i;
    EXPECT_TRUE(torch::allclose(a[i], b[i], 1e-4, 1e-5))
        << what << " output " << i << ": max difference " << (a[i] - b[i]).abs().max().item<double>();
  }
}

NavAgentOptions twoLayerOptions(AgentKind kind) {
  NavAgentOptions o = tinyOptions(kind);
  o.crossLayers = 2;  // a first layer (reused text projections) and a last one ([CLS] only)
  return o;
}

TEST(NavAgent, ShortcutsChangeNoOutputAndNoGradient) {
  for (AgentKind kind : {AgentKind::kVlnBert, AgentKind::kWinVlnBert, AgentKind::kTdStp, AgentKind::kWinStp}) {
    const NavAgentOptions o = twoLayerOptions(kind);
    NavAgent fast = evalNet(o, 5), plain = evalNet(o, 5);
    plain->setShortcuts(false);
    torch::manual_seed(6);
    const torch::Tensor ids = randomIds();
    torch::Tensor mask = fullMask();
    mask[1].narrow(0, 4, kTokens - 4).fill_(false);  // item 1 is shorter: padding in the batch
    std::vector<NavStepInput> steps;
    for (int64_t t = 0; t < 3; ++t) steps.push_back(input(o, t));
    NavState sf = fast->start(ids, mask), sp = plain->start(ids, mask);
    EXPECT_FALSE(sf.textProjected.empty());
    EXPECT_TRUE(sp.textProjected.empty());
    torch::Tensor lossF = torch::zeros({}), lossP = torch::zeros({});
    for (int64_t t = 0; t < 3; ++t) {
      const NavStepOutput of = fast->step(steps[t], sf), op = plain->step(steps[t], sp);
      expectSame(outputs(of, sf), outputs(op, sp), std::string(agentKindName(kind)) + " step " + std::to_string(t));
      // A loss that reads every output, so that every parameter's gradient is compared.
      auto loss = [](const NavStepOutput& out) {
        torch::Tensor l = torch::log_softmax(out.logits, 1).select(1, 0).sum() + out.value.pow(2).sum();
        return out.targetLogits.defined() ? l + out.targetLogits.pow(2).sum() : l;
      };
      lossF = lossF + loss(of);
      lossP = lossP + loss(op);
    }
    lossF.backward();
    lossP.backward();
    const auto pf = fast->named_parameters(), pp = plain->named_parameters();
    for (const auto& p : pf) {
      const torch::Tensor gf = p.value().grad(), gp = pp[p.key()].grad();
      ASSERT_EQ(gf.defined(), gp.defined()) << agentKindName(kind) << " " << p.key();
      if (!gf.defined()) continue;
      EXPECT_TRUE(torch::allclose(gf, gp, 1e-3, 1e-5))
          << agentKindName(kind) << " " << p.key() << ": max difference " << (gf - gp).abs().max().item<double>();
    }
  }
}

TEST(NavAgent, ARowSubsetOfTheBatchDecidesAsInTheWholeBatch) {
  for (AgentKind kind : {AgentKind::kVlnBert, AgentKind::kWinStp}) {
    const NavAgentOptions o = twoLayerOptions(kind);
    NavAgent net = evalNet(o, 7);
    torch::manual_seed(8);
    const torch::Tensor ids = randomIds();
    torch::Tensor mask = fullMask();
    mask[1].narrow(0, 3, kTokens - 3).fill_(false);
    NavState whole = net->start(ids, mask);
    const NavStepInput first = input(o, 0), second = input(o, 1);
    net->step(first, whole);
    // Item 0 ends after the first decision; item 1 goes on alone, its text cut to 3 tokens.
    const torch::Tensor one = torch::tensor({int64_t{1}});
    NavState alone = whole.rows(one);
    EXPECT_EQ(alone.text.sizes(), (c10::IntArrayRef{1, 3, 32}));
    EXPECT_EQ(alone.textProjected.front().key.size(2), 3);
    const NavStepOutput outAlone = net->step(second.rows(one), alone);
    const NavStepOutput outWhole = net->step(second, whole);
    std::vector<torch::Tensor> a = outputs(outAlone, alone), w = outputs(outWhole, whole);
    for (torch::Tensor& t : w) t = t.index_select(0, one);
    expectSame(a, w, agentKindName(kind));
  }
}

// REVERIE's object tokens: item 0 sees 3 objects, item 1 one (two padded slots).
void addObjects(NavStepInput& in, const NavAgentOptions& o) {
  constexpr int64_t kK = 3;
  in.objFeat = torch::rand({kB, kK, NavAgentOptions::objectFeatureDim()});
  in.objAngle = torch::rand({kB, kK, 4});
  in.objName = torch::randint(1, o.text.vocabSize, {kB, kK, 4}, torch::kInt64);
  in.objName[0][2][3] = 0;  // a shorter name
  in.objMask = torch::ones({kB, kK}, torch::kBool);
  in.objMask[1].narrow(0, 1, 2).fill_(false);
}

TEST(NavAgentObjects, PaddedObjectsChangeNoOutputAndTheGroundingHeadScoresOnlyRealOnes) {
  for (const AgentKind kind : {AgentKind::kTdStp, AgentKind::kWinStp, AgentKind::kVlnBert, AgentKind::kWinVlnBert}) {
    SCOPED_TRACE(agentKindName(kind));
    NavAgentOptions o = tinyOptions(kind);
    o.objects = true;
    NavAgent net = evalNet(o, 3);
    torch::NoGradGuard noGrad;
    torch::manual_seed(11);
    const torch::Tensor ids = randomIds();
    NavStepInput in = input(o, 0);
    addObjects(in, o);
    NavState s1 = net->start(ids, fullMask());
    const NavStepOutput a = net->step(in, s1);
    ASSERT_TRUE(a.objectLogits.defined());
    ASSERT_EQ(a.objectLogits.sizes(), torch::IntArrayRef({kB, 3}));
    EXPECT_LT(a.objectLogits[1][1].item<double>(), kMaskedLogit / 2);  // padding is never chosen
    EXPECT_GT(a.objectLogits[1][0].item<double>(), kMaskedLogit / 2);
    // Anything in the padded slots: the same outputs, to float rounding.
    NavStepInput changed = in;
    changed.objFeat = in.objFeat.clone();
    changed.objFeat[1].narrow(0, 1, 2).uniform_(-50, 50);
    changed.objAngle = in.objAngle.clone();
    changed.objAngle[1].narrow(0, 1, 2).uniform_(-5, 5);
    changed.objName = in.objName.clone();
    changed.objName[1].narrow(0, 1, 2).fill_(7);
    NavState s2 = net->start(ids, fullMask());
    const NavStepOutput b = net->step(changed, s2);
    EXPECT_TRUE(torch::allclose(a.logits, b.logits, 1e-5, 1e-5));
    EXPECT_TRUE(torch::allclose(a.value, b.value, 1e-5, 1e-5));
    EXPECT_TRUE(torch::allclose(a.objectLogits[1][0], b.objectLogits[1][0], 1e-5, 1e-5));
    EXPECT_TRUE(torch::allclose(a.objectLogits[0], b.objectLogits[0], 1e-5, 1e-5));
    // A real object does reach the decision: the objects are keys of every token.
    NavStepInput real = in;
    real.objFeat = in.objFeat.clone();
    real.objFeat[1][0].uniform_(-50, 50);
    NavState s3 = net->start(ids, fullMask());
    const NavStepOutput c = net->step(real, s3);
    EXPECT_FALSE(torch::allclose(a.logits[1], c.logits[1], 1e-4, 1e-4));
    EXPECT_FALSE(torch::allclose(a.objectLogits[1][0], c.objectLogits[1][0], 1e-4, 1e-4));
    // No object anywhere: an empty score row, and the step still decides.
    NavStepInput none = in;
    none.objFeat = torch::zeros({kB, 0, NavAgentOptions::objectFeatureDim()});
    none.objAngle = torch::zeros({kB, 0, 4});
    none.objName = torch::zeros({kB, 0, 4}, torch::kInt64);
    none.objMask = torch::zeros({kB, 0}, torch::kBool);
    NavState s4 = net->start(ids, fullMask());
    const NavStepOutput d = net->step(none, s4);
    EXPECT_EQ(d.objectLogits.sizes(), torch::IntArrayRef({kB, 0}));
    EXPECT_TRUE(torch::isfinite(d.logits).all().item<bool>());
  }
}

TEST(NavAgentObjects, WithoutObjectsTheAgentHasNoObjectParametersAndNoScores) {
  const NavAgentOptions o = tinyOptions(AgentKind::kTdStp);
  NavAgent net = evalNet(o, 3);
  for (const auto& p : net->named_parameters()) {
    EXPECT_NE(p.key().rfind("obj_", 0), 0u) << p.key();
    EXPECT_NE(p.key().rfind("ground_head", 0), 0u) << p.key();
  }
  torch::NoGradGuard noGrad;
  NavState s = startState(net);
  EXPECT_FALSE(net->step(input(o, 0), s).objectLogits.defined());
  // Missing object inputs for an agent with object tokens are named.
  NavAgentOptions withObjects = o;
  withObjects.objects = true;
  NavAgent reverie = evalNet(withObjects, 3);
  NavState r = startState(reverie);
  EXPECT_THROW(
      {
        try {
          reverie->step(input(withObjects, 0), r);
        } catch (const Error& e) {
          EXPECT_NE(std::string(e.what()).find("objFeat"), std::string::npos) << e.what();
          throw;
        }
      },
      Error);
}

}  // namespace
}  // namespace winnav::models
