// A process killed with SIGKILL in the middle of writing actions: after reopening, every
// action that committed is whole, none is partial, and the one that was running is marked
// interrupted.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <set>
#include <thread>

#include "blackboard/blackboard.h"
#include "support/temp_dir.h"

namespace aex::blackboard {
namespace {

using geometry::Vec3;

// The number of descriptors action `id` posts: varies so that a partial write would show.
int DescriptorsFor(ActionId id) { return 1 + static_cast<int>((id * 7) % 40); }

// The child: writes actions until killed, telling the parent each committed action id.
[[noreturn]] void WriteUntilKilled(const std::string& path, int report_fd) {
  auto bb = Blackboard::OpenFile(path);
  if (!bb.ok()) _exit(2);
  SessionId session = *(*bb)->StartSession("crash");
  ActionBatch setup;
  setup.NewEntity(EntityKind::kWorkspace, {}, "cell");
  ActionId first = *(*bb)->BeginAction({session, "test.setup", "none", 0});
  EntityId ws = (*bb)->Commit(first, std::move(setup))->entities[0];
  for (;;) {
    Result<ActionId> a = (*bb)->BeginAction({session, "range.scan", "range", ws});
    if (!a.ok()) _exit(3);
    ActionBatch b;
    EntityRef obj = b.NewEntity(EntityKind::kObject, ws, "o");
    for (int k = 0; k < DescriptorsFor(*a); ++k) {
      b.PostDescriptor(obj, "object.position", Vec3(k, static_cast<double>(*a), 0));
    }
    Observation o;
    o.info.kind = "range_scan";
    o.info.encoding = "raw";
    o.data.assign(3000, static_cast<uint8_t>(*a));
    b.AddObservation(std::move(o));
    if (!(*bb)->Commit(*a, std::move(b)).ok()) _exit(4);
    const int64_t id = *a;
    if (write(report_fd, &id, sizeof id) != sizeof id) _exit(5);
  }
}

TEST(CrashTest, SigkillMidWriteLeavesOnlyWholeActions) {
  aex::testing::TempDir dir;
  const std::string path = dir.File("crash.sqlite");
  std::set<int64_t> reported;  // every action a child said it had committed
  for (int round = 0; round < 3; ++round) {
    int fds[2];
    ASSERT_EQ(pipe(fds), 0);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      close(fds[0]);
      WriteUntilKilled(path, fds[1]);
    }
    close(fds[1]);
    // Let it commit a number of actions, then kill it at an arbitrary moment.
    int64_t last_reported = 0;
    int reports = 0;
    while (reports < 15 + 10 * round) {
      ASSERT_EQ(read(fds[0], &last_reported, sizeof last_reported),
                static_cast<ssize_t>(sizeof last_reported));
      reported.insert(last_reported);
      ++reports;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(700 * (round + 1)));
    kill(child, SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the child stopped on its own with " << status;
    // What it reported before it died had committed too.
    while (read(fds[0], &last_reported, sizeof last_reported) ==
           static_cast<ssize_t>(sizeof last_reported)) {
      reported.insert(last_reported);
    }
    close(fds[0]);

    // Reopen: every action the child saw committed is there and whole.
    auto bb = Blackboard::OpenFile(path);
    ASSERT_TRUE(bb.ok()) << bb.status().ToString();
    Snapshot s = (*bb)->snapshot();
    int interrupted = 0;
    for (size_t id = 1; id <= s->action_count(); ++id) {
      const Action* a = s->action(static_cast<ActionId>(id));
      const auto posted = s->DescriptorsOf(a->id).size();
      if (a->knowledge_source != "range.scan") continue;
      if (a->state == ActionState::kSucceeded) {
        EXPECT_EQ(posted, static_cast<size_t>(DescriptorsFor(a->id))) << "action " << a->id;
        EXPECT_EQ(a->descriptor_count, DescriptorsFor(a->id));
        EXPECT_EQ(s->ObservationsOf(a->id).size(), 1u);
      } else {
        EXPECT_EQ(posted, 0u) << "action " << a->id << " is " << Name(a->state);
        EXPECT_TRUE(s->ObservationsOf(a->id).empty());
        if (a->state == ActionState::kInterrupted) ++interrupted;
      }
      if (reported.count(a->id)) {
        EXPECT_EQ(a->state, ActionState::kSucceeded) << "committed action " << a->id << " was lost";
      }
    }
    // At most the one action that was running when the kill came, per round.
    EXPECT_LE((*bb)->interrupted_at_open().size(), 1u);
    EXPECT_LE(interrupted, round + 1);
  }
}

}  // namespace
}  // namespace aex::blackboard
