#include "exploration/order.h"

#include "base/json_file.h"
#include "exploration/engine.h"

namespace aex::exploration {

Result<Order> LoadOrder(const std::string& path) {
  Result<nlohmann::json> j = ReadJsonFile(path, "order file");
  if (!j.ok()) return j.status();
  const JsonPath root(path);
  if (!j->is_object() || j->value("format", "") != "aex-order/1" || !j->contains("steps") ||
      !(*j)["steps"].is_array()) {
    return root.Error("expected {\"format\": \"aex-order/1\", \"steps\": [...]}");
  }
  Order order{path, {}};
  const nlohmann::json& steps = (*j)["steps"];
  for (size_t i = 0; i < steps.size(); ++i) {
    const nlohmann::json& s = steps[i];
    const JsonPath where = root.At("steps").At(i);
    AEX_RETURN_IF_ERROR(CheckKeys(where, s, {"knowledge_source"}, {"targets"}));
    Result<std::string> name = GetString(where, s, "knowledge_source");
    if (!name.ok()) return name.status();
    const std::string targets =
        s.contains("targets") && s["targets"].is_string() ? s["targets"].get<std::string>() : "?";
    if (s.contains("targets") && targets != "each" && targets != "first" &&
        targets != "until_done") {
      return where.At("targets").Error("expected \"each\", \"first\" or \"until_done\", got " +
                                       Shown(s["targets"]));
    }
    order.steps.push_back(
        {*name, !s.contains("targets") || targets != "first", targets == "until_done"});
  }
  return order;
}

Status OrderReplayer::Check(const Engine& engine) const {
  for (size_t i = 0; i < order_.steps.size(); ++i) {
    const std::string& name = order_.steps[i].knowledge_source;
    if (engine.plugins().Find(name) == nullptr) {
      std::vector<std::string> names;
      for (const auto& ks : engine.plugins().knowledge_sources()) names.push_back(ks->spec().name);
      return InvalidArgument(order_.path + ": steps[" + std::to_string(i) +
                             "]: unknown knowledge source '" + name + "'" +
                             DidYouMean(name, names));
    }
  }
  return Status::Ok();
}

bool OrderReplayer::ChooseNext(Engine& engine) {
  while (index_ < order_.steps.size()) {
    const OrderStep& step = order_.steps[index_];
    bool chose = false;
    for (const scheduler::Activation& a : engine.Offer().activations) {
      if (a.knowledge_source == step.knowledge_source && !done_in_step_.count(a.target)) {
        chose = engine.Choose(a.knowledge_source, a.target, "order", order_.path).ok();
        if (!step.until_done || !chose) done_in_step_.insert(a.target);
        break;
      }
    }
    if (!chose || !step.each) {  // this step is over
      ++index_;
      done_in_step_.clear();
    }
    if (chose) return true;
  }
  return false;
}

}  // namespace aex::exploration
