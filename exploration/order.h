// A fixed order of steps to replay (aex-order/1), as the operator of the reference's
// experiment 7 chose the tasks by hand: each step names a knowledge source and runs it on
// every target it is offered for ("each"), on the first ("first"), or on every target again and
// again while it is offered ("until_done"), in the order of the file.
//
//   {"format": "aex-order/1", "steps": [{"knowledge_source": "vision.localize_objects",
//                                        "targets": "first"}, ...]}
//
// OrderReplayer is thread-compatible; use it from the exploration thread.
#pragma once

#include <set>
#include <string>
#include <vector>

#include "base/status.h"
#include "blackboard/types.h"

namespace aex::exploration {

class Engine;

struct OrderStep {
  std::string knowledge_source;
  bool each = true;
  bool until_done = false;  // on each target again while it is offered ("until_done")
};

struct Order {
  std::string path;
  std::vector<OrderStep> steps;
};

// Errors name the file, the step and what was expected.
Result<Order> LoadOrder(const std::string& path);

class OrderReplayer {
 public:
  explicit OrderReplayer(Order order) : order_(std::move(order)) {}

  // Errors: a step naming a knowledge source the engine does not have.
  Status Check(const Engine& engine) const;
  // Chooses, through the engine (as the operator "order"), the next step's next target on the
  // agenda as it is now; false when the order is done.
  bool ChooseNext(Engine& engine);

 private:
  Order order_;
  size_t index_ = 0;
  std::set<blackboard::EntityId> done_in_step_;
};

}  // namespace aex::exploration
