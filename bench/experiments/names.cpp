// The names of the trials' settings, as results files and flags spell them; seed streams.
#include "trials_support.hpp"

namespace irl::experiments {

// ---------------------------------------------------------------------------------------------

std::uint64_t SeedStream(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed * 0x9E3779B97F4A7C15ULL + (stream + 1) * 0xD1B54A32D192ED03ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

const char* LearnerName(Learner learner) {
  switch (learner) {
    case Learner::kMaxEntDrop: return "maxent-drop";
    case Learner::kIrlStar: return "irl-star";
    case Learner::kHiddenDataEm: return "hdem-exact";
    case Learner::kMaxEntComplete: return "maxent";
  }
  return "unknown";
}

bool ParseLearner(const std::string& name, Learner* learner) {
  constexpr Learner kValues[] = {Learner::kMaxEntDrop, Learner::kIrlStar, Learner::kHiddenDataEm, Learner::kMaxEntComplete};
  return ParseByName(name, kValues, LearnerName, learner);
}

const char* IrlStarStartName(IrlStarStart start) { return start == IrlStarStart::kZero ? "zero" : "random"; }

bool ParseIrlStarStart(const std::string& name, IrlStarStart* start) {
  constexpr IrlStarStart kValues[] = {IrlStarStart::kZero, IrlStarStart::kRandom};
  return ParseByName(name, kValues, IrlStarStartName, start);
}

const char* ExpertKindName(ExpertKind expert) { return expert == ExpertKind::kOptimal ? "optimal" : "soft"; }

bool ParseExpertKind(const std::string& name, ExpertKind* expert) {
  constexpr ExpertKind kValues[] = {ExpertKind::kOptimal, ExpertKind::kSoft};
  return ParseByName(name, kValues, ExpertKindName, expert);
}

const char* L2MethodName(L2Method method) {
  switch (method) {
    case L2Method::kMaxEntDrop: return "maxent-drop";
    case L2Method::kIrlStar: return "irl-star";
    case L2Method::kHdemExact: return "hdem-exact";
    case L2Method::kHdemGibbs: return "hdem-gibbs";
  }
  return "unknown";
}

bool ParseL2Method(const std::string& name, L2Method* method) {
  constexpr L2Method kValues[] = {L2Method::kMaxEntDrop, L2Method::kIrlStar, L2Method::kHdemExact,
                                  L2Method::kHdemGibbs};
  return ParseByName(name, kValues, L2MethodName, method);
}

const char* FugitiveOcclusionName(FugitiveOcclusion occlusion) {
  switch (occlusion) {
    case FugitiveOcclusion::kNone: return "none";
    case FugitiveOcclusion::kLastColumn: return "last-column";
    case FugitiveOcclusion::kUav: return "uav";
  }
  return "unknown";
}

const char* EStepMethodName(const host::LearnerEntry* method) {
  return method != nullptr ? method->name.data() : "unknown";  // the registry's names are literals
}

bool ParseEStepMethod(const std::string& name, const host::LearnerEntry** method) {
  const host::LearnerEntry* e = host::FindByName(host::kLearners, name);
  if (e == nullptr || e->family != host::LearnerFamily::kHiddenDataEm) return false;
  *method = e;
  return true;
}

const char* MStepMethodName(const host::MStepEntry* method) {
  return method != nullptr ? method->name.data() : "unknown";
}

bool ParseMStepMethod(const std::string& name, const host::MStepEntry** method) {
  const host::MStepEntry* e = host::FindByName(host::kMSteps, name);
  if (e == nullptr || e->ceres) return false;
  *method = e;
  return true;
}

const host::LearnerEntry* RegistryLearner(std::string_view name) { return host::FindByName(host::kLearners, name); }
const host::MStepEntry* RegistryMStep(std::string_view name) { return host::FindByName(host::kMSteps, name); }

const char* SgdPolicyName(SgdPolicy policy) {
  return policy == SgdPolicy::kStationary ? "stationary" : "time-indexed";
}

bool ParseSgdPolicy(const std::string& name, SgdPolicy* policy) {
  constexpr SgdPolicy kValues[] = {SgdPolicy::kTimeIndexed, SgdPolicy::kStationary};
  return ParseByName(name, kValues, SgdPolicyName, policy);
}

const char* SgdVisitationName(SgdVisitation visitation) {
  return visitation == SgdVisitation::kRecursive ? "recursive" : "carried";
}

bool ParseSgdVisitation(const std::string& name, SgdVisitation* visitation) {
  constexpr SgdVisitation kValues[] = {SgdVisitation::kCarried, SgdVisitation::kRecursive};
  return ParseByName(name, kValues, SgdVisitationName, visitation);
}

const char* RobotActionName(std::int32_t action) {
  switch (static_cast<RobotSortingAction>(action)) {
    case RobotSortingAction::kBin1Firm: return "bin1-firm";
    case RobotSortingAction::kBin1Soft: return "bin1-soft";
    case RobotSortingAction::kBin2Firm: return "bin2-firm";
    case RobotSortingAction::kBin2Soft: return "bin2-soft";
  }
  return "unknown";
}

}  // namespace irl::experiments
