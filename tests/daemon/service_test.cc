// aexd serve started on a free port with a temporary state directory, driven through the `aex`
// client to the end of scene 1, and given every bad input a network peer can give: each gets
// the right error or a closed connection, the daemon goes on serving, and the blackboard does
// not change.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "daemon/config.h"
#include "support/peer.h"
#include "support/run_command.h"
#include "support/temp_dir.h"

namespace aex::daemon {
namespace {

using nlohmann::json;

const std::string kBin = std::string(AEX_BINARY_DIR) + "/bin/";

using aex::testing::Peer;
using aex::testing::RunCommand;

// aexd serve in a child process, on a free port.
class Daemon {
 public:
  // `notify_socket`: where systemd would listen for readiness (NOTIFY_SOCKET), or "".
  explicit Daemon(const std::string& config_json, const std::string& notify_socket = "")
      : notify_socket_(notify_socket) {
    std::ofstream(dir_.File("aexd.json")) << config_json;
    Launch();
  }
  // Stops it and starts it again on the same state directory.
  void Restart() {
    Stop();
    Launch();
  }
  void Launch() {
    log_ = dir_.File("aexd.log");
    port_ = 0;
    pid_ = fork();
    if (pid_ == 0) {
      const int fd = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
      ::dup2(fd, STDERR_FILENO);
      if (!notify_socket_.empty()) ::setenv("NOTIFY_SOCKET", notify_socket_.c_str(), 1);
      const std::string aexd = kBin + "aexd", config = dir_.File("aexd.json"),
                        state = dir_.File("state");
      const std::string scene = std::string(AEX_SOURCE_DIR) + "/scenes/experiment-1.json";
      ::execl(aexd.c_str(), aexd.c_str(), "serve", "--config", config.c_str(), "--listen",
              "127.0.0.1:0", "--state-dir", state.c_str(), "--scene", scene.c_str(),
              static_cast<char*>(nullptr));
      ::_exit(127);
    }
    // The port it says it listens on.
    for (int i = 0; i < 200 && port_ == 0; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      std::ifstream in(log_);
      const std::string text((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
      const std::string marker = "listening on 127.0.0.1:";
      const size_t at = text.find(marker);
      if (at != std::string::npos && text.find('"', at) != std::string::npos) {
        port_ = std::atoi(text.c_str() + at + marker.size());
      }
    }
  }
  ~Daemon() {
    if (pid_ > 0) Stop();
  }
  int Stop() {
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = 0;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  int port() const { return port_; }
  void Signal(int signal) const { ::kill(pid_, signal); }
  std::string Log() const {
    std::ifstream in(log_);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
  // Waits (up to 10 s) for `text` in the log.
  bool LogSays(const std::string& text) const {
    for (int i = 0; i < 200; ++i) {
      if (Log().find(text) != std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }
  std::string state() const { return dir_.File("state"); }
  std::string Aex(const std::string& args, int* rc) const {
    return RunCommand(kBin + "aex --connect 127.0.0.1:" + std::to_string(port_) + " --token-file " +
                          state() + "/token " + args,
                      rc);
  }
  int64_t LastSeq() {
    Peer p(port_);
    return p.Call({{"jsonrpc", "2.0"},
                   {"method", "events.since"},
                   {"params", {{"seq", 0}, {"max", 1}}},
                   {"id", 1}})["result"]["last_seq"];
  }

 private:
  aex::testing::TempDir dir_;
  std::string notify_socket_;
  std::string log_;
  pid_t pid_ = -1;
  int port_ = 0;
};

const char* kConfig = R"({"format": "aex-config/1",
  "limits": {"idle_timeout_s": 1, "read_timeout_s": 0.5, "max_connections": 8, "max_message_bytes": 4096}})";

TEST(ServiceTest, AnExplorationOfScene1DrivenThroughTheClientToTheEnd) {
  Daemon d(kConfig);
  ASSERT_GT(d.port(), 0);
  int rc = -1;
  std::string out = d.Aex("status", &rc);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("session 1 \"session 1\" (experiment-1), mode operator"), std::string::npos)
      << out;
  // The operator picks the first step by its number on the agenda, then lets the rules run.
  out = d.Aex("agenda", &rc);
  EXPECT_NE(out.find("1  vision.localize_objects"), std::string::npos) << out;
  out = d.Aex("choose 1 --why 'look first'", &rc);
  EXPECT_EQ(rc, 0) << out;
  out = d.Aex("step", &rc);
  EXPECT_EQ(out, "ran: vision.localize_objects on 1\n");
  out = d.Aex("run --why 'the rest'", &rc);
  EXPECT_EQ(rc, 0) << out;
  std::string status;
  for (int i = 0; i < 100; ++i) {
    status = d.Aex("--json status", &rc);
    if (json::parse(status)["stop_reason"] == "nothing applicable is left") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_EQ(json::parse(status)["stop_reason"], "nothing applicable is left") << status;
  out = d.Aex("objects", &rc);
  EXPECT_NE(out.find("convex"), std::string::npos) << out;
  const json report = json::parse(d.Aex("--json report", &rc));
  ASSERT_EQ(report["objects"].size(), 1u);
  EXPECT_EQ(report["objects"][0]["truth"]["id"], "block");
  const int64_t object = json::parse(d.Aex("--json objects", &rc))[0]["id"];
  out = d.Aex("model " + std::to_string(object) + " --format obj", &rc);
  EXPECT_EQ(rc, 0);
  EXPECT_NE(out.find("\nf "), std::string::npos) << out.substr(0, 200);
  // Exported files stay in the state directory.
  out = d.Aex(
      "call model.export '{\"object\": " + std::to_string(object) + ", \"file\": \"../../etc/x\"}'",
      &rc);
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find("expected a plain file name"), std::string::npos) << out;
  EXPECT_EQ(d.Stop(), 0);
}

// The operator's weights through the client: a sensor preferred, a knowledge source disabled,
// a scheduling rule weighed (which lifts an excluding rule); each is an override with who and
// why, and an unknown name or a bad factor is refused with what was expected.
TEST(ServiceTest, TheOperatorsWeightsGoThroughTheClient) {
  Daemon d(kConfig);
  ASSERT_GT(d.port(), 0);
  int rc = -1;
  std::string out = d.Aex("prefer tactile 0.5 --why 'the laser is slow today'", &rc);
  EXPECT_EQ(rc, 0) << out;
  out = d.Aex("weight calibrate-on-request 1 --why 'calibrate the wrist'", &rc);
  EXPECT_EQ(rc, 0) << out;
  out = d.Aex("source disable vision.localize_objects --why 'no camera today'", &rc);
  EXPECT_EQ(rc, 0) << out;
  const json agenda = json::parse(d.Aex("--json agenda", &rc));
  EXPECT_EQ(agenda.dump().find("\"knowledge_source\":\"vision.localize_objects\",\"rating\""),
            std::string::npos)
      << agenda.dump();
  const std::string overrides = d.Aex("--json overrides", &rc);
  for (const char* what :
       {"prefer sensor tactile by factor 0.5", "rule calibrate-on-request weight 1",
        "disable vision.localize_objects"}) {
    EXPECT_NE(overrides.find(what), std::string::npos) << what << ": " << overrides;
  }
  out = d.Aex("weight no-such-rule 2 --why test", &rc);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(out.find("weight: no scheduling rule named 'no-such-rule' in rules/scheduling.json"),
            std::string::npos)
      << out;
  out = d.Aex("source disable nothing.here", &rc);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(out.find("no knowledge source 'nothing.here'"), std::string::npos) << out;
  out = d.Aex("prefer range 0", &rc);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(out.find("the factor must be > 0"), std::string::npos) << out;
  out = d.Aex("source enable vision.localize_objects --why 'it works again'", &rc);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(d.Aex("agenda", &rc).find("vision.localize_objects"), std::string::npos);
  EXPECT_EQ(d.Stop(), 0);
}

// A subscriber that reconnects in the middle, from the last sequence number it saw, misses
// nothing: what the two connections received is every event, in order, once.
TEST(ServiceTest, ASubscriberThatReconnectsMissesNoEvent) {
  Daemon d(kConfig);
  ASSERT_GT(d.port(), 0);
  std::vector<int64_t> seen;
  int rc = -1;
  {
    Peer first(d.port());
    const json r = first.Call(
        {{"jsonrpc", "2.0"}, {"method", "subscribe"}, {"params", {{"seq", 0}}}, {"id", 1}});
    ASSERT_EQ(r["result"]["subscribed"], true) << r.dump();
    d.Aex("run --why watch", &rc);
    ASSERT_EQ(rc, 0);
    for (int i = 0; i < 40; ++i) {
      const json e = json::parse(first.Line());
      ASSERT_EQ(e["method"], "event") << e.dump();
      seen.push_back(e["params"]["seq"]);
    }
  }  // the first connection goes away mid-exploration
  std::string status;
  for (int i = 0; i < 100; ++i) {
    status = d.Aex("--json status", &rc);
    if (!json::parse(status)["stop_reason"].get<std::string>().empty()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  const int64_t last = d.LastSeq();
  Peer again(d.port());
  again.Call(
      {{"jsonrpc", "2.0"}, {"method", "subscribe"}, {"params", {{"seq", seen.back()}}}, {"id", 2}});
  while (seen.back() < last) {
    const std::string line = again.Line();
    ASSERT_FALSE(line.empty()) << "closed after " << seen.back() << " of " << last;
    seen.push_back(json::parse(line)["params"]["seq"]);
  }
  Peer all(d.port());
  const json events = all.Call({{"jsonrpc", "2.0"},
                                {"method", "events.since"},
                                {"params", {{"seq", 0}, {"max", 100000}}},
                                {"id", 3}});
  std::vector<int64_t> expected;
  for (const json& e : events["result"]["events"]) expected.push_back(e["seq"]);
  EXPECT_EQ(seen, expected);
  EXPECT_GT(seen.size(), 100u);
  // `aex watch` follows the same stream: the first events of the session, each on a line.
  const std::string watched = d.Aex("watch --since 0 --count 3", &rc);
  EXPECT_EQ(rc, 0) << watched;
  EXPECT_EQ(watched.rfind("1  session_started 1\n", 0), 0u) << watched;
}

// The stops a session's database records (decisions that run nothing).
int StopsIn(const std::string& db) {
  int rc = -1;
  const std::string out = RunCommand(
      "sqlite3 -readonly " + db + " \"SELECT count(*) FROM decisions WHERE knowledge_source = ''\"",
      &rc);
  return rc == 0 ? std::atoi(out.c_str()) : -1;
}

// Explorations as sessions: a new one starts on an empty blackboard of its own (a subscriber is
// told and follows it), the list says what each did, an earlier one is resumed where it
// stopped, and a restart comes back to the session worked on last without recording its stop
// twice.
TEST(ServiceTest, SessionsAreCreatedListedAndResumedAfterARestart) {
  Daemon d(kConfig);
  ASSERT_GT(d.port(), 0);
  int rc = -1;
  d.Aex("choose 1 --why 'look first'", &rc);
  ASSERT_EQ(d.Aex("step", &rc), "ran: vision.localize_objects on 1\n");
  ASSERT_EQ(json::parse(d.Aex("--json objects", &rc)).size(), 1u);
  Peer watcher(d.port());
  const int64_t seen = d.LastSeq();
  watcher.Call(
      {{"jsonrpc", "2.0"}, {"method", "subscribe"}, {"params", {{"seq", seen}}}, {"id", 1}});

  std::string out = d.Aex("sessions create 'second try' --why 'a fresh start'", &rc);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("session 2 \"second try\" (experiment-1)"), std::string::npos) << out;
  EXPECT_EQ(json::parse(d.Aex("--json objects", &rc)).size(), 0u);
  // The subscriber is told, then gets the new session's events from its first.
  const json told = json::parse(watcher.Line());
  EXPECT_EQ(told["method"], "session") << told.dump();
  EXPECT_EQ(told["params"]["session"], 2);
  EXPECT_EQ(told["params"]["previous"], 1);
  const json first = json::parse(watcher.Line());
  EXPECT_EQ(first["params"]["seq"], 1);
  EXPECT_EQ(first["params"]["kind"], "session_started");
  EXPECT_EQ(first["params"]["session"], 2);

  json list = json::parse(d.Aex("--json sessions", &rc));
  ASSERT_EQ(list.size(), 2u) << list.dump();
  EXPECT_EQ(list[0]["session"], 1);
  EXPECT_EQ(list[0]["actions"], 2);  // the workspace and the look
  EXPECT_EQ(list[0]["current"], false);
  EXPECT_NE(list[0]["stop_reason"].get<std::string>().find("left for the new session 2"),
            std::string::npos)
      << list.dump();
  EXPECT_EQ(list[1]["name"], "second try");
  EXPECT_EQ(list[1]["current"], true);
  const std::string db1 = list[0]["db"];

  // A restart comes back to session 2; session 1 is resumed where it stopped.
  d.Restart();
  ASSERT_GT(d.port(), 0);
  EXPECT_EQ(json::parse(d.Aex("--json status", &rc))["session"], 2);
  out = d.Aex("sessions resume 1 --why 'go on'", &rc);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_EQ(json::parse(d.Aex("--json objects", &rc)).size(), 1u);
  const json status = json::parse(d.Aex("--json status", &rc));
  EXPECT_EQ(status["session"], 1);
  EXPECT_EQ(status["db"], db1);
  d.Restart();
  ASSERT_GT(d.port(), 0);
  EXPECT_EQ(json::parse(d.Aex("--json status", &rc))["session"], 1);
  d.Stop();
  // Its stop was recorded when it was left; nothing ran since, so neither being resumed nor the
  // two restarts recorded another.
  EXPECT_EQ(StopsIn(db1), 1);

  d.Launch();
  out = d.Aex("sessions resume 9", &rc);
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find("no session 9"), std::string::npos) << out;
  EXPECT_EQ(d.Aex("sessions resume", &rc).empty(), false);
  EXPECT_EQ(rc, 2);
  d.Aex("mode step", &rc);
  out = d.Aex("step", &rc);  // session 1 goes on from where it was
  EXPECT_EQ(out.rfind("ran: range.", 0), 0u) << out;
  EXPECT_EQ(json::parse(d.Aex("--json sessions", &rc))[0]["current"], true);
  d.Stop();
  EXPECT_EQ(StopsIn(db1), 2);  // it ran again, so the stop is recorded again
}

// SIGHUP reloads the scheduling rules: a file with a mistake is refused and the rules in force
// stay; a good one takes effect (the agenda's ratings change). SIGTERM in the middle of a run
// aborts the running action and commits what was done; a restart goes on from there.
TEST(ServiceTest, SighupReloadsTheRulesAndSigtermStopsARunSafely) {
  aex::testing::TempDir rules;
  std::filesystem::copy(std::string(AEX_SOURCE_DIR) + "/rules", rules.File("rules"));
  const std::string scheduling = rules.File("rules/scheduling.json");
  std::string policy;
  {
    std::ifstream in(scheduling);
    policy.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  Daemon d(R"({"format": "aex-config/1", "rules_dir": ")" + rules.File("rules") + R"("})");
  ASSERT_GT(d.port(), 0);
  int rc = -1;
  const auto first_rating = [&] {
    return json::parse(d.Aex("--json agenda", &rc))["activations"][0]["rating"].get<double>();
  };
  const double before = first_rating();

  std::ofstream(scheduling) << R"({"format": "aex-scheduling/1", "weights": )";
  d.Signal(SIGHUP);
  EXPECT_TRUE(d.LogSays("rules reload refused, the rules in force stay")) << d.Log();
  EXPECT_DOUBLE_EQ(first_rating(), before);

  // The top-down rule (the cell before its objects) halves the workspace's ratings; without it
  // the first rating doubles.
  const std::string top_down = R"("when": { "target_kind": "workspace" }, "multiply": 0.5)";
  ASSERT_NE(policy.find(top_down), std::string::npos);
  std::string changed = policy;
  changed.replace(changed.find(top_down), top_down.size(),
                  R"("when": { "target_kind": "workspace" }, "multiply": 1.0)");
  std::ofstream(scheduling) << changed;
  d.Signal(SIGHUP);
  EXPECT_TRUE(d.LogSays("level=info msg=\"rules reloaded\"")) << d.Log();
  EXPECT_NEAR(first_rating(), 2 * before, 1e-9);

  // SIGTERM while the rules run: the exit is clean, the actions done are kept, none is left
  // running, and a restart resumes the session.
  d.Aex("run --why 'until the signal'", &rc);
  ASSERT_EQ(rc, 0);
  for (int i = 0; i < 2000; ++i) {  // until a few actions are done
    if (json::parse(d.Aex("--json status", &rc))["actions"].get<int>() >= 3) break;
  }
  EXPECT_EQ(d.Stop(), 0);
  EXPECT_NE(d.Log().find("stopping on SIGTERM"), std::string::npos) << d.Log();
  const std::string db = d.state() + "/sessions/1.sqlite";
  const std::string running = RunCommand(
      "sqlite3 -readonly " + db + " \"SELECT count(*) FROM actions WHERE state = 'running'\"", &rc);
  EXPECT_EQ(running, "0\n");
  d.Launch();
  ASSERT_GT(d.port(), 0);
  const json status = json::parse(d.Aex("--json status", &rc));
  EXPECT_EQ(status["session"], 1);
  EXPECT_GT(status["objects"].get<int>(), 0) << status.dump();
  EXPECT_NE(d.Log().find("resumed session=1"), std::string::npos) << d.Log();
}

// `aex operate`, the reference's closed loop: the operator picks an entry with why, lets the
// rules pick one, then lets them run to the end.
TEST(ServiceTest, TheOperatorLoopPicksThenLetsTheRulesRun) {
  Daemon d(kConfig);
  ASSERT_GT(d.port(), 0);
  aex::testing::TempDir dir;
  std::ofstream(dir.File("answers")) << "1\nlook first\n\nr\n";
  int rc = -1;
  const std::string out = d.Aex("operate < " + dir.File("answers"), &rc);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("ran: vision.localize_objects on 1"), std::string::npos) << out;
  EXPECT_NE(out.find("ran: range."), std::string::npos) << out;  // the rules' pick
  EXPECT_NE(out.find("stopped: nothing applicable is left"), std::string::npos) << out;
  const json overrides = json::parse(d.Aex("--json overrides", &rc));
  bool chosen = false;
  for (const json& o : overrides) chosen = chosen || o["why"] == "look first";
  EXPECT_TRUE(chosen) << overrides.dump();
}

TEST(ServiceTest, BadInputGetsTheRightErrorAndChangesNothing) {
  Daemon d(kConfig);
  ASSERT_GT(d.port(), 0);
  const int64_t before = d.LastSeq();
  {
    Peer p(d.port());
    p.Send("{not json\n");
    EXPECT_EQ(json::parse(p.Line())["error"]["code"], -32700);
    p.Send("[1, 2]\n");
    EXPECT_EQ(json::parse(p.Line())[1]["error"]["code"], -32600);
    EXPECT_EQ(p.Call({{"jsonrpc", "2.0"},
                      {"method", "entity.get"},
                      {"params", {{"id", "two"}}},
                      {"id", 7}})["error"]["code"],
              -32602);
    EXPECT_EQ(p.Call({{"jsonrpc", "2.0"}, {"method", "no.such"}, {"id", 8}})["error"]["code"],
              -32601);
    // Without the token, or with a wrong one, nothing that changes anything runs.
    EXPECT_EQ(p.Call({{"jsonrpc", "2.0"}, {"method", "control.step"}, {"id", 9}})["error"]["code"],
              -32001);
    EXPECT_EQ(p.Call({{"jsonrpc", "2.0"},
                      {"method", "auth"},
                      {"params", {{"token", "nope"}}},
                      {"id", 10}})["error"]["code"],
              -32001);
    EXPECT_EQ(p.Call({{"jsonrpc", "2.0"}, {"method", "control.run"}, {"id", 11}})["error"]["code"],
              -32001);
    // An oversized line: told, then closed.
    p.Send(std::string(5000, 'x') + "\n");
    EXPECT_EQ(json::parse(p.Line())["error"]["code"], -32005);
    EXPECT_TRUE(p.Closed());
  }
  {
    Peer p(d.port());  // a line that never ends: closed after the read timeout
    p.Send("{\"jsonrpc\": \"2.0\", \"method\": ");
    EXPECT_EQ(json::parse(p.Line())["error"]["code"], -32600);
    EXPECT_TRUE(p.Closed());
  }
  {
    Peer p(d.port());  // a client that says nothing: closed after the idle timeout
    EXPECT_EQ(json::parse(p.Line())["error"]["code"], -32004);
    EXPECT_TRUE(p.Closed());
  }
  {
    // Hundreds of connections: past the limit (8 here) each is told and closed.
    std::vector<std::unique_ptr<Peer>> many;
    for (int i = 0; i < 8; ++i) many.push_back(std::make_unique<Peer>(d.port()));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    std::vector<std::unique_ptr<Peer>> extra;
    for (int i = 0; i < 300; ++i) extra.push_back(std::make_unique<Peer>(d.port()));
    int refused = 0;
    for (auto& p : extra) {
      const std::string line = p->Line();
      refused += !line.empty() && json::parse(line)["error"]["code"] == -32004 && p->Closed();
    }
    EXPECT_EQ(refused, 300);
  }
  // The daemon goes on serving, and nothing on the blackboard changed.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  Peer p(d.port());
  EXPECT_EQ(p.Call({{"jsonrpc", "2.0"}, {"method", "version"}, {"id", 1}})["result"]["protocol"],
            "aex-rpc/1");
  EXPECT_EQ(d.LastSeq(), before);
}

// Under systemd (Type=notify) aexd says READY=1 once it listens, and how it is doing.
TEST(ServiceTest, ItTellsSystemdWhenItIsReady) {
  aex::testing::TempDir dir;
  const std::string path = dir.File("notify");
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  timeval tv{10, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  Daemon d(kConfig, path);
  ASSERT_GT(d.port(), 0);
  std::string got;
  for (int i = 0; i < 3 && got.find("READY=1") == std::string::npos; ++i) {
    char buf[512];
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    got.append(buf, static_cast<size_t>(n)).append("\n");
  }
  ::close(fd);
  EXPECT_NE(got.find("READY=1"), std::string::npos) << got;
  EXPECT_NE(got.find("STATUS=listening on 127.0.0.1:" + std::to_string(d.port())),
            std::string::npos)
      << got;
}

TEST(ServiceTest, ConfigurationMistakesNameTheKey) {
  aex::testing::TempDir dir;
  const std::string path = dir.File("c.json");
  ServiceConfig c;
  std::ofstream(path) << R"({"format": "aex-config/1", "listn": "127.0.0.1:1"})";
  EXPECT_EQ(LoadConfig(path, &c).message(),
            path +
                ": unknown key 'listn' (did you mean 'listen'?); expected one of "
                "format, listen, state_dir, scene, rules_dir, plugin_dir, token, "
                "force_calibration, limits");
  std::ofstream(path) << R"({"limits": {"max_connections": 0}})";
  EXPECT_EQ(LoadConfig(path, &c).message(),
            path + ": limits.max_connections: expected a number in [1, 10000], got 0");
  std::ofstream(path) << R"({"listen": "0.0.0.0:99999"})";
  EXPECT_EQ(LoadConfig(path, &c).message(), path +
                                                ": listen: listen address '0.0.0.0:99999': the "
                                                "port '99999' is not a number from 0 to 65535");
  std::ofstream(path) << R"({"listen": "0.0.0.0:7707", "state_dir": "/tmp/x", "scene": "s.json"})";
  ServiceConfig open;
  ASSERT_TRUE(LoadConfig(path, &open).ok());
  EXPECT_EQ(CheckConfig(open).message(),
            "listening on 0.0.0.0 (beyond loopback) needs a configured token ('token' in the "
            "configuration); "
            "refusing to start without one");
  // A force calibration file that does not read is refused before the service starts.
  std::ofstream(dir.File("fc.json")) << R"({"format": "aex-force-calibration/1"})";
  std::ofstream(path) << R"({"state_dir": "/tmp/x", "scene": "s.json", "force_calibration": ")" +
                             dir.File("fc.json") + "\"}";
  ServiceConfig calibrated;
  ASSERT_TRUE(LoadConfig(path, &calibrated).ok());
  EXPECT_EQ(CheckConfig(calibrated).message(),
            dir.File("fc.json") +
                ": calibration: 'date' must be the time it was made, as 2026-12-18T06:30:00Z");
  std::ofstream(path) << R"({"listen": "0.0.0.0:7707", "state_dir": "/tmp/x", "scene": "s.json"})";
  int rc = -1;
  const std::string out = RunCommand(kBin + "aexd check-config " + path, &rc);
  EXPECT_EQ(rc, 0);
  EXPECT_NE(out.find("but it cannot start as it is: listening on 0.0.0.0"), std::string::npos)
      << out;
}

}  // namespace
}  // namespace aex::daemon
