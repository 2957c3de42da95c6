#pragma once
/// The navigation agents of the paper's main table (paper IV, SPEC section 10), one module
/// with four kinds sharing the text encoder, the token embeddings and the cross-modal layers:
///
///  - kVlnBert: a recurrent state token (initialised from the instruction's [CLS]) next to the
///    observation tokens; the action head scores candidates and stop from their outputs times
///    the state's output; the state is updated from its output and the attended candidates.
///  - kWinVlnBert: kVlnBert whose action probabilities are multiplied by roomPrior, the
///    locality map's probability of the instructed room type in each candidate's direction
///    (stop: at the agent's own cell), i.e. logits + log(roomPriorEps + roomPrior).
///  - kTdStp: TD-STP. Visual stream [history CLS | history tokens | observation | scene].
///    History token of step t: f_V(panorama mean) + f_R(arrival angle) + f_T(t) + f_P(l_t) +
///    type; outputs are fed back as the next step's history (recurrent). Scene tokens
///    (imaginary scene tokens): f_P(l_i) ⊙ x_0 on a G×G world-aligned grid around the start
///    (G = 5, 6 m), outputs fed back. History-to-history attention is limited to adjacent
///    nodes (histAdjacency). The action head scores [history | observation]: jumps back to
///    visited nodes, candidates and stop. A target head scores the scene cells; a critic
///    reads x_0 ⊙ history CLS.
///  - kWinStp: kTdStp plus the locality map (paper III-E, Fig. 4): each step the scene tokens
///    add c_i = f_P(l_i) ⊙ x_0 ⊙ f_M(M_i), where M is the Locality Predictor's egocentric map
///    moved onto the scene grid by the agent's pose (sceneMap), and every view token adds a
///    room-type / instructed-room / orientation / distance feature (viewRoom). Its actions
///    take kWinVlnBert's fusion too: candidates and stop add log(roomPriorEps + roomPrior),
///    a jump back adds log(roomPriorEps + histPrior), the map's probability of the instructed
///    room at that node when it was visited.
///
/// REVERIE (options.objects): the objects seen from the agent's viewpoint become tokens of the
/// visual stream after the observation ([state | observation | objects] for VLN-BERT,
/// [history CLS | history | observation | objects | scene] for STP). An object token is
/// f_O(category one-hot, box area, width, height, views seeing it, how much of its name and of
/// its category's name the instruction contains) + the mean word embedding
/// of its name + f_A(heading, elevation of the box centre) + the agent's position + an object
/// type vector; objects are keys for every token and take part in no action. A grounding head
/// scores them from their outputs times the instruction's [CLS] output (STP) or the state's
/// output (VLN-BERT): objectLogits, masked where objMask is false.
///
/// Observation layout, every kind: slot 0 is stop, slots 1..C the candidates, then the other
/// panorama views; obsMask says which slots exist. Angles are [cos θ, sin θ, cos φ, sin φ] of
/// the heading θ and elevation φ relative to the agent. Positions are metres relative to the
/// episode start, world axes. Logits of impossible actions are −1e9 (finite, so that a
/// cross-entropy over a fully masked row stays finite). Tensors only.
#include <cstdint>
#include <string>
#include <torch/torch.h>
#include <vector>

#include "winnav/models/AgentKind.h"
#include "winnav/models/CrossModal.h"
#include "winnav/models/TextEncoder.h"

namespace winnav::models {

constexpr double kMaskedLogit = -1e9;

/// Nav-type embedding indices (TD-STP's 0/1/2, plus history and scene tokens).
enum NavTokenType : int64_t { kTokOther = 0, kTokCandidate = 1, kTokStop = 2, kTokHistory = 3, kTokScene = 4 };

struct NavAgentOptions {
  AgentKind kind = AgentKind::kTdStp;
  TextEncoderOptions text = TextEncoderOptions::small();
  int64_t featureDim = 74;    ///< D of the view features
  int64_t crossLayers = 2;    ///< small and medium 2, paper 4
  int64_t maxSteps = 50;      ///< size of the step embedding f_T (later steps share the last)
  int64_t sceneGrid = 5;      ///< G, odd
  double sceneSpacingM = 6.0;
  int64_t mapClasses = 31;    ///< locality classes (30 room types + none)
  double dropout = 0.1;
  double featureDropout = 0.3;  ///< on the raw view features, training only
  double roomPriorEps = 0.1;    ///< WIN agents: floor of the multiplied map probability
  bool objects = false;         ///< REVERIE: object tokens and the grounding head
  /// The agent's own fields (text lists its own).
  template <typename Self, typename Visit>
  static void fields(Self& c, Visit&& visit) {
    visit(Field("kind", "agent"), c.kind);
    visit(Field("featureDim", "view feature size").atLeast(1), c.featureDim);
    visit(Field("crossLayers", "cross-modal layers").atLeast(1), c.crossLayers);
    visit(Field("maxSteps", "size of the step embedding").atLeast(1), c.maxSteps);
    visit(Field("sceneGrid", "scene grid cells per side (odd)").atLeast(1), c.sceneGrid);
    visit(Field("sceneSpacingM", "scene grid spacing, metres").above(0), c.sceneSpacingM);
    visit(Field("mapClasses", "locality classes").atLeast(2), c.mapClasses);
    visit(Field("dropout", "dropout").inOpen(0, 1), c.dropout);
    visit(Field("featureDropout", "dropout on the raw view features").inOpen(0, 1), c.featureDropout);
    visit(Field("roomPriorEps", "floor of the multiplied map probability").above(0).atMost(100), c.roomPriorEps);
    visit(Field("objects", "object tokens and the grounding head (REVERIE)"), c.objects);
  }
  /// 128-d, 4 heads, 2 text + 2 cross-modal layers: trains on 2 CPU cores in minutes.
  static NavAgentOptions small(AgentKind kind, int64_t featureDim);
  /// small at twice the width: 256-d, 4 heads, 2 text + 2 cross-modal layers (about 4x the
  /// arithmetic of small per token).
  static NavAgentOptions medium(AgentKind kind, int64_t featureDim);
  /// 768-d, 12 heads, 9 text + 4 cross-modal layers (HAMT / TD-STP sizes).
  static NavAgentOptions paper(AgentKind kind, int64_t featureDim);
  int64_t hidden() const { return text.hidden; }
  int64_t sceneCells() const { return sceneGrid * sceneGrid; }
  /// Per-cell size of sceneMap: class distribution + probability of the instructed room type +
  /// log(1 + observations).
  int64_t sceneMapDim() const { return mapClasses + 2; }
  /// Per-view size of viewRoom: class distribution in the view's sector + probability of the
  /// instructed room type there + cos, sin, distance.
  int64_t viewRoomDim() const { return mapClasses + 4; }
  /// Per-object size of objFeat: the 42 mpcat40 slots (one-hot) + box area, width, height
  /// (fractions of the view) + the share of the 36 views that see the object + the shares of
  /// its name's and of its category name's word pieces that the instruction contains.
  static constexpr int64_t kObjectCategories = 42;
  /// objFeat slots of the shares of the name's and of the category name's word pieces that the
  /// instruction contains.
  static constexpr int64_t kObjectNameMention = kObjectCategories + 4;
  static constexpr int64_t kObjectCategoryMention = kObjectCategories + 5;
  static constexpr int64_t objectFeatureDim() { return kObjectCategories + 6; }
  /// Throws Error naming the field.
  void validate() const;
};

/// One decision step of a batch of B agents (built by train/ from the environment). O is the
/// observation length, N the number of history tokens after this step's token is appended.
struct NavStepInput {
  torch::Tensor obsFeat;   ///< [B, O, D] float
  torch::Tensor obsAngle;  ///< [B, O, 4]
  torch::Tensor obsType;   ///< [B, O] int64, NavTokenType
  torch::Tensor obsPos;    ///< [B, O, 3] metres from the start (stop, other views: the agent's)
  torch::Tensor obsMask;   ///< [B, O] bool, slot exists
  torch::Tensor obsAction; ///< [B, O] bool, slot is a possible action (stop, candidates)
  // STP only: this step's history token (the node the agent stands on).
  torch::Tensor histFeat;       ///< [B, D] mean of the 36 view features
  torch::Tensor histAngle;      ///< [B, 4] arrival heading relative to the start heading
  torch::Tensor histPos;        ///< [B, 3]
  torch::Tensor step;           ///< [B] int64, decisions taken so far
  torch::Tensor histValid;      ///< [B, N] bool, token exists
  torch::Tensor histAdjacency;  ///< [B, N, N] bool, same or adjacent nodes (self-loops set)
  torch::Tensor histAction;     ///< [B, N] bool, a jump to this token's node is allowed
  // WIN only.
  torch::Tensor sceneMap;   ///< [B, G², sceneMapDim] (kWinStp)
  torch::Tensor viewRoom;   ///< [B, O, viewRoomDim] (kWinStp)
  torch::Tensor roomPrior;  ///< [B, O] in [0, 1] (WIN agents; 1 = no information)
  torch::Tensor histPrior;  ///< [B, N] in [0, 1] (kWinStp): roomPrior's stop slot at each history node
  // REVERIE only (options.objects); K may be 0.
  torch::Tensor objFeat;   ///< [B, K, objectFeatureDim()]
  torch::Tensor objAngle;  ///< [B, K, 4] of the box centre, relative to the agent
  torch::Tensor objName;   ///< [B, K, W] int64 word-piece ids of the object's name, 0 = none
  torch::Tensor objMask;   ///< [B, K] bool, object exists
  /// The items `index` [B'] (int64) of the batch, every defined tensor.
  NavStepInput rows(const torch::Tensor& index) const;
};

/// A well-formed random step input for benchmarks and tests: `batch` agents at decision `step`
/// (step + 1 history tokens, all valid, adjacent and allowed), observation slots stop +
/// `candidates` + 36 views with the stop and candidates possible, random features, angles,
/// types and positions, the WIN inputs `options` calls for and, with options.objects,
/// `objects` objects per item (all present).
NavStepInput randomStepInput(const NavAgentOptions& options, int64_t batch, int64_t step, int64_t candidates,
                             int64_t objects = 8);

/// Recurrent state of a batch between steps.
struct NavState {
  torch::Tensor text, textMask;  ///< [B, L, H] encoded once per episode, [B, L] bool
  torch::Tensor history;         ///< [B, N, H] STP: outputs of the previous step (N may be 0)
  torch::Tensor historyCls;      ///< [B, 1, H]
  torch::Tensor scene;           ///< [B, G², H] STP
  torch::Tensor state;           ///< [B, H] VLN-BERT state token
  /// The text's projections of the layers whose text input is state.text at every step (STP:
  /// the first layer; VLN-BERT, whose text stays as is: every layer), made by start() when
  /// the shortcuts are on; empty otherwise.
  std::vector<HeadProjections> textProjected;
  /// The items `index` [B'] (int64), the text cut to the longest of them (padding only goes).
  NavState rows(const torch::Tensor& index) const;
};

struct NavStepOutput {
  /// [B, N + O] for STP (history tokens first), [B, O] for VLN-BERT.
  torch::Tensor logits;
  torch::Tensor value;         ///< [B], the critic
  torch::Tensor targetLogits;  ///< [B, G²] STP, else undefined
  torch::Tensor objectLogits;  ///< [B, K] with options.objects (masked objects kMaskedLogit), else undefined
  int64_t historyTokens = 0;   ///< N (0 for VLN-BERT): where the observation slots start
};

class NavAgentImpl : public torch::nn::Module {
 public:
  explicit NavAgentImpl(const NavAgentOptions& options);

  /// Encodes the instructions: ids [B, L] int64, mask [B, L] bool.
  NavState start(const torch::Tensor& ids, const torch::Tensor& mask);
  /// One decision; `state` is read and replaced. Throws Error on inconsistent shapes.
  NavStepOutput step(const NavStepInput& in, NavState& state);

  /// Fixed scene-cell positions [G², 3] (metres from the start, world axes; index i·G + j is
  /// x = −R + i·s, y = −R + j·s, R = (G − 1)/2 · s).
  torch::Tensor scenePositions() const;
  const NavAgentOptions& options() const { return options_; }
  TextEncoder textEncoder() const { return text_; }

  /// Shortcuts that skip work whose result is unused or already known, and change no result
  /// beyond float rounding (dropout draws aside): the text's projections of the layers whose
  /// text input does not change are computed once per episode (start), the last layer's text
  /// stream only at [CLS] (STP: the only text output read), and callers such as the trainer's
  /// rollout step only the items still navigating. On by default; off gives the plain
  /// computation, for tests and for `winnav bench train --no-shortcuts`. Not saved.
  void setShortcuts(bool on) { shortcuts_ = on; }
  bool shortcuts() const { return shortcuts_; }

 private:
  torch::Tensor embedObservation(const NavStepInput& in);
  /// [B, K, H] object tokens, or undefined without options.objects.
  torch::Tensor embedObjects(const NavStepInput& in);
  torch::Tensor encodePosition(const torch::Tensor& pos);

  NavAgentOptions options_;
  bool shortcuts_ = true;
  TextEncoder text_{nullptr};
  torch::nn::Linear featProj_{nullptr}, angleProj_{nullptr}, posProj_{nullptr};
  torch::nn::LayerNorm featNorm_{nullptr}, angleNorm_{nullptr}, posNorm_{nullptr}, tokNorm_{nullptr};
  torch::nn::Embedding navType_{nullptr}, stepEmb_{nullptr};
  FastDropout featDrop_{nullptr}, drop_{nullptr};
  std::vector<CrossModalLayer> layers_;
  torch::nn::Sequential actionHead_{nullptr}, critic_{nullptr};
  // STP
  torch::Tensor historyCls_;
  torch::nn::Sequential historyMapper_{nullptr}, targetHead_{nullptr};
  // VLN-BERT
  torch::nn::Linear stateInit_{nullptr}, stateUpdate_{nullptr};
  // WIN
  torch::nn::Sequential mapProj_{nullptr}, viewRoomProj_{nullptr};
  // REVERIE
  torch::nn::Linear objProj_{nullptr};
  torch::nn::LayerNorm objNorm_{nullptr};
  torch::Tensor objType_;
  torch::nn::Sequential groundHead_{nullptr};
};
TORCH_MODULE(NavAgent);

}  // namespace winnav::models
