#pragma once
/// The four navigation agents of the paper's main table, as one choice (no LibTorch here, so
/// configs and the CLI can name an agent without the model's headers).
#include <string>

#include "winnav/core/EnumNames.h"

namespace winnav::models {

enum class AgentKind { kVlnBert, kWinVlnBert, kTdStp, kWinStp };

/// "vlnbert", "win-vlnbert", "tdstp", "win-stp".
inline const NameTable<AgentKind, 4>& names(AgentKind) {
  static constexpr NameTable<AgentKind, 4> kNames{{{AgentKind::kVlnBert, "vlnbert"},
                                                   {AgentKind::kWinVlnBert, "win-vlnbert"},
                                                   {AgentKind::kTdStp, "tdstp"},
                                                   {AgentKind::kWinStp, "win-stp"}}};
  return kNames;
}

/// Throws Error "agent: unknown kind '<name>' (expected vlnbert, ...)".
inline AgentKind parseAgentKind(const std::string& name) { return parseEnum<AgentKind>(name, "agent", "kind"); }
inline const char* agentKindName(AgentKind kind) { return enumName(kind); }
/// The paper's row label: "VLN-BERT", "WIN + VLN-BERT", "TD-STP", "WIN + STP".
inline const char* agentKindLabel(AgentKind kind) {
  switch (kind) {
    case AgentKind::kVlnBert: return "VLN-BERT";
    case AgentKind::kWinVlnBert: return "WIN + VLN-BERT";
    case AgentKind::kTdStp: return "TD-STP";
    case AgentKind::kWinStp: return "WIN + STP";
  }
  return "?";
}
/// Whether the kind reads the Locality Predictor's map / uses the STP token layout.
inline bool usesLocality(AgentKind kind) { return kind == AgentKind::kWinVlnBert || kind == AgentKind::kWinStp; }
inline bool usesStp(AgentKind kind) { return kind == AgentKind::kTdStp || kind == AgentKind::kWinStp; }

}  // namespace winnav::models
