// State dicts (models/StateDict.h). Unit: winnav's own writer and reader agree with each other
// and with the module archives torch::save writes, and bad files are refused by name. Files:
// Debian's PyTorch (python3-torch, /usr/bin/python3) writes what winnav must read — Hugging Face
// BERT checkpoints, OrderedDicts with _metadata, views, half and integer tensors, a pickle that
// would run code — and reads what winnav writes; a BERT encoder written from the Hugging Face
// formulas in Python gives the outputs winnav's TextEncoder gives with the same weights. Those
// skip with a message where python3-torch is absent.
#include <gtest/gtest.h>
#include <torch/torch.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "winnav/core/Error.h"
#include "winnav/models/AgentKind.h"
#include "winnav/models/NavAgent.h"
#include "winnav/models/StateDict.h"
#include "winnav/models/TextEncoder.h"

namespace winnav::models {
namespace {
namespace fs = std::filesystem;

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("winnav_state_dict_" + std::to_string(getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

const char* kPython = "/usr/bin/python3";
const fs::path kTool = fs::path(WINNAV_TEST_DATA_DIR) / ".." / "models" / "state_dict_tool.py";

bool havePythonTorch() {
  static const bool have =
      std::system((std::string(kPython) + " -c 'import torch' > /dev/null 2>&1").c_str()) == 0;
  return have;
}

#define SKIP_WITHOUT_PYTHON_TORCH()                                                                   \
  if (!havePythonTorch()) GTEST_SKIP() << "no python3-torch at /usr/bin/python3 (apt-get install "  \
                                          "python3-torch; scripts/setup.sh installs it)"

void tool(const std::string& args) {
  const std::string command = std::string(kPython) + " '" + kTool.string() + "' " + args;
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
}

// In file order: the order of a state dict is part of what is compared.
nlohmann::ordered_json readJson(const fs::path& file) {
  std::ifstream in(file);
  return nlohmann::ordered_json::parse(in);
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TextEncoderOptions bertOptions() {
  TextEncoderOptions o = TextEncoderOptions::small();
  o.vocabSize = 50;
  o.hidden = 16;
  o.layers = 2;
  o.heads = 4;
  o.intermediate = 32;
  o.maxPositions = 20;
  o.dropout = 0;
  return o;
}

std::vector<double> asDoubles(const torch::Tensor& t) {
  const torch::Tensor d = t.to(torch::kDouble).contiguous().flatten();
  return {d.data_ptr<double>(), d.data_ptr<double>() + d.numel()};
}

TEST(StateDict, WhatIsWrittenIsReadBackInOrder) {
  TempDir dir;
  const torch::Tensor base = torch::arange(12, torch::kFloat).reshape({3, 4});
  const NamedTensors tensors = {{"b.weight", base},
                                {"a.column", base.select(1, 2)},  // a view: written contiguous
                                {"ids", torch::tensor({5, -7}, torch::kInt64)},
                                {"half", torch::tensor({1.5, -2.0}).to(torch::kHalf)}};
  writeStateDict(tensors, dir.path / "sd.pt");
  EXPECT_TRUE(isTorchSaveFile(dir.path / "sd.pt"));
  const NamedTensors back = readStateDict(dir.path / "sd.pt");
  ASSERT_EQ(back.size(), tensors.size());
  for (size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].first, tensors[i].first);
    EXPECT_EQ(back[i].second.dtype(), tensors[i].second.dtype());
    EXPECT_TRUE(torch::equal(back[i].second, tensors[i].second)) << back[i].first;
  }
  EXPECT_NE(errorOf([&] { writeStateDict({{"x", base}, {"x", base}}, dir.path / "twice.pt"); }).find("twice"),
            std::string::npos);
}

TEST(StateDict, ModuleArchivesFlattenToTheModulesNames) {
  TempDir dir;
  torch::manual_seed(3);
  TextEncoder enc(bertOptions());
  std::ostringstream bytes;
  torch::save(enc, bytes);
  std::ofstream(dir.path / "enc.pt", std::ios::binary) << bytes.str();
  EXPECT_FALSE(isTorchSaveFile(dir.path / "enc.pt"));  // a TorchScript archive
  const NamedTensors flat = readModuleArchive(dir.path / "enc.pt");
  const auto params = enc->named_parameters();
  ASSERT_EQ(flat.size(), params.size());
  for (const auto& [name, t] : flat) EXPECT_TRUE(torch::equal(t, params[name])) << name;
  // Written back in the archive's shape, torch::load reads it into a fresh module.
  NamedTensors doubled = flat;
  for (auto& [name, t] : doubled) t = t * 2;
  writeModuleArchiveLike(dir.path / "enc.pt", doubled, dir.path / "doubled.pt");
  torch::manual_seed(4);
  TextEncoder other(bertOptions());
  torch::load(other, (dir.path / "doubled.pt").string());
  for (const auto& p : other->named_parameters()) {
    EXPECT_TRUE(torch::allclose(p.value(), params[p.key()] * 2)) << p.key();
  }
  doubled.pop_back();
  EXPECT_NE(errorOf([&] { writeModuleArchiveLike(dir.path / "enc.pt", doubled, dir.path / "short.pt"); })
                .find("no tensor '" + flat.back().first + "'"),
            std::string::npos);
}

TEST(StateDict, BadFilesAreRefusedByName) {
  TempDir dir;
  const fs::path missing = dir.path / "none.pt", text = dir.path / "notes.txt";
  std::ofstream(text) << "not a state dict\n";
  EXPECT_NE(errorOf([&] { readStateDict(missing); }).find("none.pt: no such state dict file"), std::string::npos);
  EXPECT_NE(errorOf([&] { readStateDict(text); }).find("notes.txt: not a torch.save file"), std::string::npos);
  // A truncated archive.
  writeStateDict({{"w", torch::ones({64})}}, dir.path / "whole.pt");
  std::ifstream in(dir.path / "whole.pt", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  std::ofstream(dir.path / "cut.pt", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  EXPECT_NE(errorOf([&] { readStateDict(dir.path / "cut.pt"); }).find("cut.pt"), std::string::npos);
  EXPECT_NE(errorOf([&] { readModuleArchive(text); }).find("notes.txt: not a winnav checkpoint"), std::string::npos);
}

TEST(StateDict, ExportedNamesPutTheTextEncoderUnderBert) {
  EXPECT_EQ(exportedAgentName("text.layer1.attn_norm.weight"), "bert.encoder.layer.1.attention.output.LayerNorm.weight");
  EXPECT_EQ(exportedAgentName("text.words.weight"), "bert.embeddings.word_embeddings.weight");
  EXPECT_EQ(exportedAgentName("cross0.cross.query.weight"), "cross0.cross.query.weight");
  EXPECT_EQ(bertModelName("module.bert.embeddings.LayerNorm.gamma"), "embeddings.LayerNorm.weight");
  EXPECT_EQ(bertModelName("bert.encoder.layer.0.output.LayerNorm.beta"), "encoder.layer.0.output.LayerNorm.bias");
}

TEST(StateDictFiles, WinnavReadsWhatPyTorchWrites) {
  SKIP_WITHOUT_PYTHON_TORCH();
  TempDir dir;
  tool("write-mixed '" + (dir.path / "mixed.pt").string() + "'");
  tool("describe '" + (dir.path / "mixed.pt").string() + "' '" + (dir.path / "mixed.json").string() + "'");
  const nlohmann::ordered_json expected = readJson(dir.path / "mixed.json");
  EXPECT_EQ(expected["type"], "OrderedDict");
  const NamedTensors read = readStateDict(dir.path / "mixed.pt");
  // Every top-level tensor, in order, then the nested one under its dotted name; "step" (an
  // int) is not a tensor.
  std::vector<std::string> names;
  for (const auto& [name, t] : read) names.push_back(name);
  std::vector<std::string> want;
  for (const auto& [name, d] : expected["tensors"].items()) want.push_back(name);
  want.push_back("nested.inner.w");
  EXPECT_EQ(names, want);
  for (const auto& [name, t] : read) {
    if (name == "nested.inner.w") {
      EXPECT_TRUE(torch::equal(t, torch::full({2, 2}, 3.0)));
      continue;
    }
    const nlohmann::ordered_json& d = expected["tensors"][name];
    EXPECT_EQ(t.sizes().vec(), d["shape"].get<std::vector<int64_t>>()) << name;
    EXPECT_EQ(asDoubles(t), d["values"].get<std::vector<double>>()) << name;
  }
  EXPECT_EQ(read[1].second.dtype(), torch::kHalf);
  EXPECT_EQ(read[2].second.dtype(), torch::kInt64);
  EXPECT_EQ(read[3].second.dtype(), torch::kBool);
}

TEST(StateDictFiles, APickleThatWouldRunCodeIsRefusedByName) {
  SKIP_WITHOUT_PYTHON_TORCH();
  TempDir dir;
  tool("write-evil '" + (dir.path / "evil.pt").string() + "'");
  const std::string e = errorOf([&] { readStateDict(dir.path / "evil.pt"); });
  EXPECT_NE(e.find("evil.pt: data.pkl refers to posix.system"), std::string::npos) << e;
}

TEST(StateDictFiles, PyTorchReadsWhatWinnavWrites) {
  SKIP_WITHOUT_PYTHON_TORCH();
  TempDir dir;
  const NamedTensors tensors = {{"bert.embeddings.word_embeddings.weight", torch::arange(6, torch::kFloat).reshape({3, 2})},
                                {"action_head.0.bias", torch::tensor({-0.25, 4.0})},
                                {"steps", torch::tensor({3, 1}, torch::kInt64)}};
  writeStateDict(tensors, dir.path / "w.pt");
  tool("describe '" + (dir.path / "w.pt").string() + "' '" + (dir.path / "w.json").string() + "'");
  const nlohmann::ordered_json got = readJson(dir.path / "w.json");
  ASSERT_EQ(got["tensors"].size(), tensors.size());
  for (const auto& [name, t] : tensors) {
    ASSERT_TRUE(got["tensors"].contains(name)) << name;
    EXPECT_EQ(got["tensors"][name]["shape"].get<std::vector<int64_t>>(), t.sizes().vec());
    EXPECT_EQ(got["tensors"][name]["values"].get<std::vector<double>>(), asDoubles(t));
  }
  EXPECT_EQ(got["tensors"]["steps"]["dtype"], "int64");
}

// The outputs a BERT computed by the Hugging Face formulas in PyTorch gives for fixed ids.
std::vector<double> pythonBert(const fs::path& stateDict, const std::string& ids, const fs::path& out) {
  tool("forward '" + stateDict.string() + "' 4 " + ids + " '" + out.string() + "'");
  const nlohmann::ordered_json j = readJson(out);
  EXPECT_EQ(j["layers"], 2);
  return j["output"].get<std::vector<double>>();
}

double maxDiff(const std::vector<double>& a, const std::vector<double>& b) {
  EXPECT_EQ(a.size(), b.size());
  double worst = 0;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) worst = std::max(worst, std::abs(a[i] - b[i]));
  return worst;
}

TEST(StateDictFiles, AHuggingFaceBertGivesPyTorchsOutputsInWinnav) {
  SKIP_WITHOUT_PYTHON_TORCH();
  TempDir dir;
  // bert. prefix, LayerNorm gamma/beta, a pooler and a pre-training head beside the encoder.
  const fs::path hf = dir.path / "pytorch_model.bin";
  tool("write-bert '" + hf.string() + "' 16 2 4 32 50 20 7");
  const std::vector<double> expected = pythonBert(hf, "2,17,5,33,9,3", dir.path / "hf.json");

  TextEncoder enc(bertOptions());
  enc->eval();
  enc->loadNamedWeights(hf);
  const torch::Tensor ids = torch::tensor({{2, 17, 5, 33, 9, 3}}, torch::kInt64);
  const torch::Tensor out = enc->forward(ids, torch::ones_like(ids).to(torch::kBool));
  EXPECT_LT(maxDiff(asDoubles(out), expected), 1e-4);

  // And the other way: winnav's encoder exported under Hugging Face names, run by PyTorch.
  torch::manual_seed(11);
  TextEncoder mine(bertOptions());
  mine->eval();
  NamedTensors exported;
  for (const auto& p : mine->named_parameters()) exported.emplace_back(exportedAgentName("text." + p.key()), p.value());
  writeStateDict(exported, dir.path / "mine.pt");
  const torch::Tensor mineOut = mine->forward(ids, torch::ones_like(ids).to(torch::kBool));
  EXPECT_LT(maxDiff(asDoubles(mineOut), pythonBert(dir.path / "mine.pt", "2,17,5,33,9,3", dir.path / "mine.json")),
            1e-4);
}

TEST(StateDictFiles, ABertOfAnotherShapeIsRefusedNamingTheTensor) {
  SKIP_WITHOUT_PYTHON_TORCH();
  TempDir dir;
  const fs::path hf = dir.path / "wide.bin";
  tool("write-bert '" + hf.string() + "' 24 2 4 32 50 20 7");
  TextEncoder enc(bertOptions());
  const std::string e = errorOf([&] { enc->loadNamedWeights(hf); });
  EXPECT_NE(e.find("wide.bin: 'embeddings.word_embeddings.weight' has shape [50, 24]"), std::string::npos) << e;
}

// A whole agent: winnav's TD-STP exported, loaded by the PyTorch model of bench/tdstp_torch.py
// (the same architecture written in Python), and both given the same instructions and three
// decision steps: the action logits agree.
TEST(StateDictFiles, AnExportedTdStpGivesPyTorchsActionLogits) {
  SKIP_WITHOUT_PYTHON_TORCH();
  TempDir dir;
  torch::NoGradGuard noGrad;
  torch::manual_seed(21);
  NavAgent net(NavAgentOptions::small(AgentKind::kTdStp, 74));
  net->eval();
  NamedTensors exported;
  for (const auto& p : net->named_parameters()) exported.emplace_back(exportedAgentName(p.key()), p.value());
  writeStateDict(exported, dir.path / "agent.pt");

  constexpr int64_t B = 2, L = 9, kSteps = 3;
  torch::manual_seed(22);
  const torch::Tensor ids = torch::randint(1000, 2000, {B, L}, torch::kInt64);
  torch::Tensor mask = torch::ones({B, L}, torch::kBool);
  mask.index_put_({1, torch::indexing::Slice(6, L)}, false);  // a shorter second instruction
  NamedTensors inputs = {{"ids", ids}, {"mask", mask}};
  std::vector<NavStepInput> steps(kSteps);
  for (int64_t t = 0; t < kSteps; ++t) {
    NavStepInput& in = steps[static_cast<size_t>(t)];
    in = randomStepInput(net->options(), B, t, 3);
    const std::string p = "t" + std::to_string(t) + ".";
    for (const auto& [name, tensor] : std::vector<std::pair<std::string, torch::Tensor>>{
             {"obs_feat", in.obsFeat}, {"obs_angle", in.obsAngle}, {"obs_type", in.obsType}, {"obs_pos", in.obsPos},
             {"obs_mask", in.obsMask}, {"obs_action", in.obsAction}, {"hist_feat", in.histFeat},
             {"hist_angle", in.histAngle}, {"hist_pos", in.histPos}, {"step", in.step}, {"hist_valid", in.histValid},
             {"hist_adj", in.histAdjacency}, {"hist_action", in.histAction}}) {
      inputs.emplace_back(p + name, tensor);
    }
  }
  writeStateDict(inputs, dir.path / "inputs.pt");
  tool("tdstp-logits '" + (dir.path / "agent.pt").string() + "' '" + (dir.path / "inputs.pt").string() + "' " +
       std::to_string(kSteps) + " '" + (dir.path / "logits.json").string() + "'");
  const nlohmann::ordered_json python = readJson(dir.path / "logits.json");
  NavState state = net->start(ids, mask);
  for (int64_t t = 0; t < kSteps; ++t) {
    const NavStepOutput out = net->step(steps[static_cast<size_t>(t)], state);
    const std::vector<double> mine = asDoubles(out.logits),
                              theirs = python["logits"][static_cast<size_t>(t)].get<std::vector<double>>();
    ASSERT_EQ(mine.size(), theirs.size());
    // Impossible actions carry a large negative logit on both sides (their constants differ).
    std::vector<double> allowedMine, allowedTheirs;
    for (size_t i = 0; i < mine.size(); ++i) {
      EXPECT_EQ(mine[i] < -1e3, theirs[i] < -1e3) << "step " << t << ", slot " << i;
      if (theirs[i] >= -1e3) allowedMine.push_back(mine[i]), allowedTheirs.push_back(theirs[i]);
    }
    EXPECT_EQ(allowedMine.size(), static_cast<size_t>(B * (t + 1 + 4)));  // history jumps, stop, 3 candidates
    EXPECT_LT(maxDiff(allowedMine, allowedTheirs), 1e-4) << "step " << t;
  }
}

}  // namespace
}  // namespace winnav::models
