#include "winnav/models/NavAgent.h"

#include <cmath>
#include <optional>

#include "winnav/core/EgoGrid.h"
#include "winnav/core/Error.h"
#include "winnav/core/PhaseClock.h"
#include "winnav/core/ViewGrid.h"

namespace winnav::models {

namespace {

torch::nn::Sequential mlp(int64_t in, int64_t hidden, int64_t out, double dropout) {
  return torch::nn::Sequential(torch::nn::Linear(in, hidden), torch::nn::ReLU(),
                               torch::nn::LayerNorm(torch::nn::LayerNormOptions({hidden}).eps(1e-12)),
                               FastDropout(dropout), torch::nn::Linear(hidden, out));
}

const HeadProjections& projectedText(const NavState& state, size_t layer) {
  static const HeadProjections kNone;
  return layer < state.textProjected.size() ? state.textProjected[layer] : kNone;
}

void checkShape(const torch::Tensor& t, std::initializer_list<int64_t> shape, const char* name) {
  WINNAV_CHECK(t.defined(), "NavAgent: input '", name, "' is missing");
  WINNAV_CHECK(t.sizes() == c10::IntArrayRef(shape), "NavAgent: input '", name, "' has shape ", t.sizes(),
               ", expected ", c10::IntArrayRef(shape));
}

}  // namespace

NavAgentOptions NavAgentOptions::small(AgentKind kind, int64_t featureDim) {
  NavAgentOptions o;
  o.kind = kind;
  o.featureDim = featureDim;
  o.text = TextEncoderOptions::small();
  o.crossLayers = 2;
  return o;
}

NavAgentOptions NavAgentOptions::medium(AgentKind kind, int64_t featureDim) {
  NavAgentOptions o = small(kind, featureDim);
  o.text = TextEncoderOptions::medium();
  return o;
}

NavAgentOptions NavAgentOptions::paper(AgentKind kind, int64_t featureDim) {
  NavAgentOptions o;
  o.kind = kind;
  o.featureDim = featureDim;
  o.text = TextEncoderOptions::paper();
  o.crossLayers = 4;
  return o;
}

void NavAgentOptions::validate() const {
  text.validate();
  validateFields(*this, "NavAgentOptions");
  WINNAV_CHECK(sceneGrid % 2 == 1, "NavAgentOptions: sceneGrid must be odd, got ", sceneGrid);
}

NavAgentImpl::NavAgentImpl(const NavAgentOptions& options) : options_(options) {
  options_.validate();
  const int64_t h = options_.hidden();
  const double p = options_.dropout;
  auto norm = [&] { return torch::nn::LayerNorm(torch::nn::LayerNormOptions({h}).eps(1e-12)); };
  text_ = register_module("text", TextEncoder(options_.text));
  featProj_ = register_module("feat_proj", torch::nn::Linear(options_.featureDim, h));
  angleProj_ = register_module("angle_proj", torch::nn::Linear(4, h));
  posProj_ = register_module("pos_proj", torch::nn::Linear(3, h));
  featNorm_ = register_module("feat_norm", norm());
  angleNorm_ = register_module("angle_norm", norm());
  posNorm_ = register_module("pos_norm", norm());
  tokNorm_ = register_module("tok_norm", norm());
  navType_ = register_module("nav_type", torch::nn::Embedding(5, h));
  stepEmb_ = register_module("step_emb", torch::nn::Embedding(options_.maxSteps, h));
  featDrop_ = register_module("feat_drop", FastDropout(options_.featureDropout));
  drop_ = register_module("drop", FastDropout(p));
  for (int64_t i = 0; i < options_.crossLayers; ++i) {
    layers_.push_back(register_module("cross" + std::to_string(i),
                                      CrossModalLayer(h, options_.text.heads, options_.text.intermediate, p)));
  }
  actionHead_ = register_module("action_head", mlp(h, h, 1, p));
  critic_ = register_module("critic", mlp(h, h, 1, p));
  if (usesStp(options_.kind)) {
    historyCls_ = register_parameter("history_cls", torch::randn({1, 1, h}) * 0.02);
    historyMapper_ = register_module("history_mapper", mlp(h, h, h, p));
    targetHead_ = register_module("target_head", mlp(h, h / 2, 1, p));
  } else {
    stateInit_ = register_module("state_init", torch::nn::Linear(h, h));
    stateUpdate_ = register_module("state_update", torch::nn::Linear(2 * h, h));
  }
  if (options_.kind == AgentKind::kWinStp) {
    mapProj_ = register_module("map_proj", torch::nn::Sequential(torch::nn::Linear(options_.sceneMapDim(), h),
                                                                 torch::nn::LayerNorm(torch::nn::LayerNormOptions({h}))));
    viewRoomProj_ = register_module(
        "view_room_proj", torch::nn::Sequential(torch::nn::Linear(options_.viewRoomDim(), h),
                                                torch::nn::LayerNorm(torch::nn::LayerNormOptions({h}))));
  }
  if (options_.objects) {
    objProj_ = register_module("obj_proj", torch::nn::Linear(NavAgentOptions::objectFeatureDim(), h));
    objNorm_ = register_module("obj_norm", norm());
    objType_ = register_parameter("obj_type", torch::randn({h}) * 0.02);
    groundHead_ = register_module("ground_head", mlp(h, h, 1, p));
  }
}

NavStepInput NavStepInput::rows(const torch::Tensor& index) const {
  NavStepInput r = *this;
  for (torch::Tensor* t : {&r.obsFeat, &r.obsAngle, &r.obsType, &r.obsPos, &r.obsMask, &r.obsAction, &r.histFeat,
                           &r.histAngle, &r.histPos, &r.step, &r.histValid, &r.histAdjacency, &r.histAction,
                           &r.sceneMap, &r.viewRoom, &r.roomPrior, &r.histPrior, &r.objFeat, &r.objAngle,
                           &r.objName, &r.objMask}) {
    if (t->defined()) *t = t->index_select(0, index.to(t->device()));
  }
  return r;
}

NavState NavState::rows(const torch::Tensor& index) const {
  NavState r;
  const torch::Tensor idx = index.to(text.device());
  r.textMask = textMask.index_select(0, idx);
  // Instructions are left-aligned: everything after the longest kept one is padding.
  const torch::Tensor used = r.textMask.any(0).nonzero();
  const int64_t length = used.numel() == 0 ? 1 : used.max().item<int64_t>() + 1;
  r.textMask = r.textMask.narrow(1, 0, length);
  r.text = text.index_select(0, idx).narrow(1, 0, length);
  for (auto [from, to] : {std::pair{&history, &r.history}, {&historyCls, &r.historyCls}, {&scene, &r.scene},
                          {&state, &r.state}}) {
    if (from->defined()) *to = from->index_select(0, idx);
  }
  for (const HeadProjections& p : textProjected) r.textProjected.push_back(p.rows(idx, length));
  return r;
}

torch::Tensor NavAgentImpl::scenePositions() const {
  const SceneGrid grid{options_.sceneGrid, options_.sceneSpacingM};
  const int64_t g = grid.grid;
  torch::Tensor pos = torch::zeros({g * g, 3});
  auto a = pos.accessor<float, 2>();
  for (int64_t i = 0; i < g; ++i) {
    for (int64_t j = 0; j < g; ++j) {
      a[i * g + j][0] = static_cast<float>(grid.offsetM(i));
      a[i * g + j][1] = static_cast<float>(grid.offsetM(j));
    }
  }
  return pos;
}

torch::Tensor NavAgentImpl::encodePosition(const torch::Tensor& pos) {
  // Metres in units of the scene spacing keep the inputs of the linear layer near 1.
  return posNorm_(posProj_(pos / options_.sceneSpacingM));
}

NavState NavAgentImpl::start(const torch::Tensor& ids, const torch::Tensor& mask) {
  const phases::PhaseScope phase("model: text encoder");
  NavState s;
  s.text = text_->forward(ids, mask);
  s.textMask = mask;
  const int64_t b = ids.size(0), h = options_.hidden();
  const torch::Tensor cls = s.text.select(1, 0);
  if (usesStp(options_.kind)) {
    s.history = torch::zeros({b, 0, h}, s.text.options());
    s.historyCls = historyCls_.expand({b, 1, h});
    s.scene = encodePosition(scenePositions().to(s.text.device())).unsqueeze(0) * cls.unsqueeze(1);
  } else {
    s.state = torch::tanh(stateInit_(cls));
  }
  if (shortcuts_) {
    const size_t constantText = usesStp(options_.kind) ? 1 : layers_.size();
    for (size_t i = 0; i < constantText; ++i) s.textProjected.push_back(layers_[i]->projectText(s.text));
  }
  return s;
}

torch::Tensor NavAgentImpl::embedObservation(const NavStepInput& in) {
  const phases::PhaseScope phase("model: observation tokens");
  torch::Tensor x = featNorm_(featProj_(featDrop_(in.obsFeat))) + angleNorm_(angleProj_(in.obsAngle)) +
                    navType_(in.obsType) + encodePosition(in.obsPos);
  if (options_.kind == AgentKind::kWinStp) x = x + viewRoomProj_->forward(in.viewRoom);
  return drop_(tokNorm_(x));
}

torch::Tensor NavAgentImpl::embedObjects(const NavStepInput& in) {
  if (!options_.objects) return {};
  const phases::PhaseScope phase("model: observation tokens");
  const int64_t b = in.obsFeat.size(0);
  WINNAV_CHECK(in.objFeat.defined() && in.objFeat.dim() == 3 && in.objFeat.size(0) == b,
               "NavAgent: input 'objFeat' must be [B, K, ", NavAgentOptions::objectFeatureDim(), "]");
  const int64_t k = in.objFeat.size(1);
  checkShape(in.objFeat, {b, k, NavAgentOptions::objectFeatureDim()}, "objFeat");
  checkShape(in.objAngle, {b, k, 4}, "objAngle");
  checkShape(in.objMask, {b, k}, "objMask");
  WINNAV_CHECK(in.objName.defined() && in.objName.dim() == 3 && in.objName.size(0) == b && in.objName.size(1) == k,
               "NavAgent: input 'objName' must be [B, K, W]");
  // The name: the mean of its word pieces' embeddings (id 0, [PAD], is no word).
  const torch::Tensor present = in.objName.ne(0).unsqueeze(-1).to(in.objFeat.scalar_type());
  const torch::Tensor words = (text_->embedWords(in.objName) * present).sum(2) / present.sum(2).clamp_min(1);
  // The agent's position: the stop slot's.
  const torch::Tensor here = encodePosition(in.obsPos.narrow(1, 0, 1));
  const torch::Tensor x = objNorm_(objProj_(in.objFeat)) + words + angleNorm_(angleProj_(in.objAngle)) + here + objType_;
  return drop_(tokNorm_(x));
}

NavStepOutput NavAgentImpl::step(const NavStepInput& in, NavState& state) {
  const phases::PhaseScope phase("model: heads, masks, glue");
  const int64_t b = state.text.size(0);
  WINNAV_CHECK(in.obsFeat.defined() && in.obsFeat.dim() == 3, "NavAgent: input 'obsFeat' must be [B, O, D]");
  const int64_t o = in.obsFeat.size(1);
  checkShape(in.obsFeat, {b, o, options_.featureDim}, "obsFeat");
  checkShape(in.obsAngle, {b, o, 4}, "obsAngle");
  checkShape(in.obsType, {b, o}, "obsType");
  checkShape(in.obsPos, {b, o, 3}, "obsPos");
  checkShape(in.obsMask, {b, o}, "obsMask");
  checkShape(in.obsAction, {b, o}, "obsAction");
  const torch::Tensor obs = embedObservation(in);
  const torch::Tensor objects = embedObjects(in);
  const int64_t k = objects.defined() ? objects.size(1) : 0;
  // The object tokens and their key mask, after the observation's (empty without objects).
  auto withObjects = [&](std::vector<torch::Tensor> tokens, std::vector<torch::Tensor> masks) {
    if (k > 0) {
      tokens.push_back(objects);
      masks.push_back(in.objMask);
    }
    return std::pair{torch::cat(tokens, 1), torch::cat(masks, 1)};
  };
  // Grounding: the objects' outputs against `query` [B, 1, H].
  auto groundObjects = [&](const torch::Tensor& objOut, const torch::Tensor& query, NavStepOutput& out) {
    if (!options_.objects) return;
    if (k == 0) {
      out.objectLogits = torch::zeros({b, 0}, query.options());
      return;
    }
    out.objectLogits =
        groundHead_->forward(objOut * query).squeeze(-1).masked_fill(in.objMask.logical_not(), kMaskedLogit);
  };
  NavStepOutput out;
  if (!usesStp(options_.kind)) {
    // [state | observation | objects]
    const torch::Tensor one = torch::ones({b, 1}, in.obsMask.options());
    const auto [visual, keyMask] = withObjects({state.state.unsqueeze(1), obs}, {one, in.obsMask});
    const int64_t lv = visual.size(1);
    const torch::Tensor selfMask = additiveKeyMask(keyMask, visual.scalar_type()).expand({b, lv, lv});
    torch::Tensor t = state.text, v = visual;
    // Recurrent VLN-BERT: the instruction is keys and values only; the state token carries it.
    {
      const phases::PhaseScope layers("model: cross-modal layers");
      for (size_t i = 0; i < layers_.size(); ++i) {
        std::tie(t, v) = layers_[i]->forward(t, state.textMask, v, keyMask, selfMask, false, projectedText(state, i));
      }
    }
    const torch::Tensor stateOut = v.select(1, 0);
    const torch::Tensor obsOut = v.narrow(1, 1, o);
    groundObjects(v.narrow(1, 1 + o, k), stateOut.unsqueeze(1), out);
    torch::Tensor logits = actionHead_->forward(obsOut * stateOut.unsqueeze(1)).squeeze(-1);
    if (options_.kind == AgentKind::kWinVlnBert) {
      checkShape(in.roomPrior, {b, o}, "roomPrior");
      logits = logits + torch::log(options_.roomPriorEps + in.roomPrior);
    }
    logits = logits.masked_fill(in.obsAction.logical_not(), kMaskedLogit);
    const torch::Tensor attended = (torch::softmax(logits, 1).unsqueeze(-1) * obsOut).sum(1);
    state.state = torch::tanh(stateUpdate_(torch::cat({stateOut, attended}, 1)));
    out.logits = logits;
    out.value = critic_->forward(stateOut).squeeze(-1);
    return out;
  }

  // STP: append this step's history token, then [history CLS | history | observation | scene].
  const int64_t n = state.history.size(1) + 1, g2 = options_.sceneCells();
  checkShape(in.histFeat, {b, options_.featureDim}, "histFeat");
  checkShape(in.histAngle, {b, 4}, "histAngle");
  checkShape(in.histPos, {b, 3}, "histPos");
  checkShape(in.step, {b}, "step");
  checkShape(in.histValid, {b, n}, "histValid");
  checkShape(in.histAdjacency, {b, n, n}, "histAdjacency");
  checkShape(in.histAction, {b, n}, "histAction");
  std::optional<phases::PhaseScope> tokens(std::in_place, "model: history and scene tokens");
  const torch::Tensor token =
      drop_(tokNorm_(featNorm_(featProj_(featDrop_(in.histFeat))) + angleNorm_(angleProj_(in.histAngle)) +
                     stepEmb_(in.step.clamp_max(options_.maxSteps - 1)) + encodePosition(in.histPos) +
                     navType_(torch::full({b}, static_cast<int64_t>(kTokHistory), in.step.options()))));
  const torch::Tensor history = torch::cat({state.history, token.unsqueeze(1)}, 1);
  const torch::Tensor cls = state.text.select(1, 0);
  torch::Tensor scene = state.scene;
  if (options_.kind == AgentKind::kWinStp) {
    checkShape(in.sceneMap, {b, g2, options_.sceneMapDim()}, "sceneMap");
    checkShape(in.viewRoom, {b, o, options_.viewRoomDim()}, "viewRoom");
    const torch::Tensor cellPos = encodePosition(scenePositions().to(state.text.device())).unsqueeze(0);
    scene = scene + cellPos * cls.unsqueeze(1) * mapProj_->forward(in.sceneMap);
  }
  const torch::Tensor one = torch::ones({b, 1}, in.obsMask.options());
  auto [front, frontMask] = withObjects({state.historyCls, history, obs}, {one, in.histValid, in.obsMask});
  const torch::Tensor visual = torch::cat({front, scene}, 1);
  const torch::Tensor keyMask = torch::cat({frontMask, torch::ones({b, g2}, in.obsMask.options())}, 1);
  const torch::Tensor selfMask = historyConnectivityMask(keyMask, in.histAdjacency, 1);
  tokens.reset();
  torch::Tensor t = state.text, v = visual;
  {
    const phases::PhaseScope layers("model: cross-modal layers");
    for (size_t i = 0; i < layers_.size(); ++i) {
      // Only the last layer's [CLS] of the text stream is read below.
      const int64_t textQueries = shortcuts_ && i + 1 == layers_.size() ? 1 : -1;
      std::tie(t, v) =
          layers_[i]->forward(t, state.textMask, v, keyMask, selfMask, true, projectedText(state, i), textQueries);
    }
  }
  WINNAV_ASSERT(v.size(1) == 1 + n + o + k + g2);
  const torch::Tensor textCls = t.select(1, 0).unsqueeze(1);
  const torch::Tensor histOut = v.narrow(1, 1, n), obsOut = v.narrow(1, 1 + n, o);
  const torch::Tensor sceneOut = v.narrow(1, 1 + n + o + k, g2);
  groundObjects(v.narrow(1, 1 + n + o, k), textCls, out);
  const torch::Tensor candidates = torch::cat({historyMapper_->forward(histOut), obsOut}, 1);
  torch::Tensor logits = actionHead_->forward(candidates * textCls).squeeze(-1);
  if (options_.kind == AgentKind::kWinStp) {
    checkShape(in.roomPrior, {b, o}, "roomPrior");
    checkShape(in.histPrior, {b, n}, "histPrior");
    logits = logits + torch::log(options_.roomPriorEps + torch::cat({in.histPrior, in.roomPrior}, 1));
  }
  const torch::Tensor allowed = torch::cat({in.histAction.logical_and(in.histValid), in.obsAction}, 1);
  out.logits = logits.masked_fill(allowed.logical_not(), kMaskedLogit);
  out.targetLogits = targetHead_->forward(sceneOut * textCls).squeeze(-1);
  out.value = critic_->forward(textCls.squeeze(1) * v.select(1, 0)).squeeze(-1);
  out.historyTokens = n;
  state.history = histOut;
  state.historyCls = v.narrow(1, 0, 1);
  state.scene = sceneOut;
  return out;
}

NavStepInput randomStepInput(const NavAgentOptions& options, int64_t batch, int64_t step, int64_t candidates,
                             int64_t objects) {
  NavStepInput in;
  const int64_t b = batch, t = step, obsLen = 1 + candidates + kNumViews, d = options.featureDim;
  in.obsFeat = torch::rand({b, obsLen, d});
  in.obsAngle = torch::rand({b, obsLen, 4});
  in.obsType = torch::randint(0, 3, {b, obsLen}, torch::kInt64);
  in.obsPos = torch::randn({b, obsLen, 3});
  in.obsMask = torch::ones({b, obsLen}, torch::kBool);
  in.obsAction = torch::zeros({b, obsLen}, torch::kBool);
  in.obsAction.narrow(1, 0, 1 + candidates).fill_(true);
  in.histFeat = torch::rand({b, d});
  in.histAngle = torch::rand({b, 4});
  in.histPos = torch::randn({b, 3});
  in.step = torch::full({b}, t, torch::kInt64);
  in.histValid = torch::ones({b, t + 1}, torch::kBool);
  in.histAdjacency = torch::ones({b, t + 1, t + 1}, torch::kBool);
  in.histAction = torch::ones({b, t + 1}, torch::kBool);
  in.sceneMap = torch::rand({b, options.sceneCells(), options.sceneMapDim()});
  in.viewRoom = torch::rand({b, obsLen, options.viewRoomDim()});
  in.roomPrior = torch::rand({b, obsLen});
  in.histPrior = torch::rand({b, t + 1});
  if (options.objects) {
    in.objFeat = torch::rand({b, objects, NavAgentOptions::objectFeatureDim()});
    in.objAngle = torch::rand({b, objects, 4});
    in.objName = torch::randint(1, options.text.vocabSize, {b, objects, 3}, torch::kInt64);
    in.objMask = torch::ones({b, objects}, torch::kBool);
  }
  return in;
}

}  // namespace winnav::models
