// The service over loopback, side by side in one run with a minimal Boost.Asio line server that
// answers each line at once with a reply as long as the service's (the practical limit of one
// connection's round trips), and the exploration with 0, 1, 10 and 100 subscribers.
//
//   build/bin/service_bench [--calls N] [--repetitions R]
//
// 1. `status` and `objects` (50 objects on the blackboard) on one connection, one request at a
//    time: requests per second and the median round trip, against the line server: the ratio.
// 2. Fan-out: an exploration of scene 6 in a new session each time, with S subscribers reading
//    every event from the first: the exploration thread's processor time (its growth against
//    no subscriber), the events each subscriber received (all of them, in order) and how long
//    after the stop the last subscriber had the last one.
// Each figure is the median of the repetitions (5 by default).
#include <sys/socket.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <boost/asio/buffers_iterator.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read_until.hpp>
#include <boost/asio/streambuf.hpp>
#include <boost/asio/write.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "blackboard/blackboard.h"
#include "daemon/server.h"
#include "daemon/service.h"
#include "daemon/sim_cell.h"
#include "rules/rulebook.h"
#include "support/peer.h"

namespace {

namespace asio = boost::asio;
using aex::testing::Peer;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

const std::string kSource = AEX_SOURCE_DIR;
const std::string kScene = kSource + "/scenes/experiment-6.json";

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// Answers every line with `reply_bytes` bytes (the line, padded), on its own thread.
class LineServer {
 public:
  explicit LineServer(size_t reply_bytes) : reply_bytes_(reply_bytes), acceptor_(io_) {
    const asio::ip::tcp::endpoint at(asio::ip::make_address("127.0.0.1"), 0);
    acceptor_.open(at.protocol());
    acceptor_.bind(at);
    acceptor_.listen();
    Accept();
    thread_ = std::thread([this] { io_.run(); });
  }
  ~LineServer() {
    io_.stop();
    thread_.join();
  }
  int port() const { return acceptor_.local_endpoint().port(); }

 private:
  struct Connection : std::enable_shared_from_this<Connection> {
    Connection(asio::ip::tcp::socket s, size_t n) : socket(std::move(s)), reply_bytes(n) {}
    void Read() {
      asio::async_read_until(
          socket, in, '\n', [self = shared_from_this()](boost::system::error_code ec, size_t n) {
            if (ec) return;
            self->reply.assign(asio::buffers_begin(self->in.data()),
                               asio::buffers_begin(self->in.data()) + n - 1);
            self->in.consume(n);
            self->reply.resize(std::max(self->reply.size(), self->reply_bytes - 1), ' ');
            self->reply += '\n';
            asio::async_write(self->socket, asio::buffer(self->reply),
                              [self](boost::system::error_code e, size_t) {
                                if (!e) self->Read();
                              });
          });
    }
    asio::ip::tcp::socket socket;
    size_t reply_bytes;
    asio::streambuf in;
    std::string reply;
  };
  void Accept() {
    acceptor_.async_accept([this](boost::system::error_code ec, asio::ip::tcp::socket s) {
      if (!ec) std::make_shared<Connection>(std::move(s), reply_bytes_)->Read();
      Accept();
    });
  }
  size_t reply_bytes_;
  asio::io_context io_;
  asio::ip::tcp::acceptor acceptor_;
  std::thread thread_;
};

// `calls` round trips of `line`: requests per second and the median round trip in µs.
struct Rate {
  double per_second = 0, median_us = 0;
  size_t reply_bytes = 0;
};
Rate RoundTrips(int port, const std::string& line, int calls) {
  Peer p(port);
  std::vector<double> each;
  each.reserve(static_cast<size_t>(calls));
  Rate r;
  for (int i = 0; i < 100; ++i) {  // warm-up
    p.Send(line);
    r.reply_bytes = p.Line().size() + 1;
  }
  const Clock::time_point start = Clock::now();
  for (int i = 0; i < calls; ++i) {
    const Clock::time_point t = Clock::now();
    p.Send(line);
    if (p.Line().empty()) {
      std::fprintf(stderr, "the server closed the connection\n");
      std::exit(1);
    }
    each.push_back(Seconds(Clock::now() - t) * 1e6);
  }
  r.per_second = calls / Seconds(Clock::now() - start);
  r.median_us = Median(each);
  return r;
}

// Session 1 of a state directory: the cell's session with 50 objects, each with a model's
// features, a position and six surfaces.
void Populate(const std::string& state_dir, const std::string& cell_name) {
  namespace bb = aex::blackboard;
  bb::BlackboardOptions options;
  (void)aex::rules::Rulebook::LoadDirectory(kSource + "/rules")
      ->RegisterDescriptors(&options.registry);
  std::filesystem::create_directories(state_dir + "/sessions");
  auto board =
      std::move(*bb::Blackboard::OpenFile(state_dir + "/sessions/1.sqlite", std::move(options)));
  const bb::SessionId session = *board->StartSession(cell_name);
  const bb::ActionId setup = *board->BeginAction({session, "operator.workspace", "none", 0});
  bb::ActionBatch batch;
  const bb::EntityRef ws = batch.NewEntity(bb::EntityKind::kWorkspace, {}, "cell");
  batch.PostDescriptor(
      ws, "workspace.bounds",
      aex::geometry::Box3(aex::geometry::Vec3(0, 0, 0), aex::geometry::Vec3(1, 1, 0.5)));
  for (int i = 0; i < 50; ++i) {
    const bb::EntityRef o = batch.NewEntity(bb::EntityKind::kObject, ws, "o" + std::to_string(i));
    batch.PostDescriptor(o, "object.position", aex::geometry::Vec3(0.01 * i, 0.2, 0.03));
    batch.PostDescriptor(o, "object.category", std::string("convex"));
    const json model = {{"complete", true},
                        {"features",
                         {{"surfaces", 6},
                          {"vertices", 8},
                          {"edges", 12},
                          {"parallel_pairs", 3},
                          {"volume_m3", 0.000112533 + i * 1e-7}}},
                        {"vertices", json::array()},
                        {"planes", json::array()},
                        {"faces", json::array()}};
    batch.PostDescriptor(o, "object.model", bb::JsonText{model.dump()});
    for (int f = 0; f < 6; ++f) {
      const bb::EntityRef s = batch.NewEntity(bb::EntityKind::kSurface, o, "s");
      aex::geometry::Vec3 n = aex::geometry::Vec3::Zero();
      n[f / 2] = f % 2 == 0 ? 1 : -1;
      batch.PostDescriptor(s, "surface.plane", *aex::geometry::Plane::Create(n, 0.02));
    }
  }
  if (!board->Commit(setup, std::move(batch)).ok()) {
    std::fprintf(stderr, "cannot populate the blackboard\n");
    std::exit(1);
  }
}

std::string Request(const std::string& method, const json& params = json::object()) {
  return json{{"jsonrpc", "2.0"}, {"method", method}, {"params", params}, {"id", 1}}.dump() + "\n";
}

json Call(Peer& p, const std::string& method, const json& params = json::object()) {
  p.Send(Request(method, params));
  const std::string line = p.Line();
  const json r = json::parse(line);
  if (r.contains("error")) {
    std::fprintf(stderr, "%s: %s\n", method.c_str(), line.c_str());
    std::exit(1);
  }
  return r["result"];
}

// One exploration in a new session with `subscribers` reading every event.
struct Exploration {
  double thread_cpu_s = 0;  // the exploration thread's processor time
  double wall_s = 0;        // from run to the stop
  double lag_s = 0;         // from the stop seen until every subscriber had the last event
  int64_t events = 0;       // of the session
  bool complete = true;     // every subscriber got every event, in order
};
Exploration Explore(int port, Peer& control, int subscribers) {
  const json created = Call(control, "sessions.create", {{"name", "bench"}});
  const int64_t session = created["session"];
  std::atomic<int64_t> stop_seq{-1};
  std::atomic<int> done{0};
  std::atomic<bool> complete{true};
  std::vector<std::thread> readers;
  std::vector<Clock::time_point> received(static_cast<size_t>(subscribers));
  std::vector<std::unique_ptr<Peer>> peers;
  for (int i = 0; i < subscribers; ++i) {
    peers.push_back(std::make_unique<Peer>(port));
    Call(*peers.back(), "subscribe", {{"session", session}, {"seq", 0}});
  }
  for (int i = 0; i < subscribers; ++i) {
    readers.emplace_back([&, i, p = peers[static_cast<size_t>(i)].get()] {
      int64_t last = 0;
      while (stop_seq.load() < 0 || last < stop_seq.load()) {
        if (!p->Readable(20)) continue;
        const std::string line = p->Line();
        if (line.empty()) {
          complete = false;
          break;
        }
        // Our own event lines: the number after "seq": (not a whole parse, so that a hundred
        // readers on two cores measure the server rather than themselves).
        const size_t at = line.find("\"seq\":");
        const int64_t seq = at == std::string::npos ? -1 : std::atoll(line.c_str() + at + 6);
        if (seq != last + 1) complete = false;
        last = seq;
        received[static_cast<size_t>(i)] = Clock::now();
      }
      ++done;
    });
  }
  const double cpu_before = Call(control, "status")["thread_cpu_s"];
  const Clock::time_point start = Clock::now();
  Call(control, "control.run");
  json status;
  do {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    status = Call(control, "status");
  } while (status["stop_reason"].get<std::string>().empty());
  const Clock::time_point stopped = Clock::now();
  Exploration e;
  e.wall_s = Seconds(stopped - start);
  e.thread_cpu_s = status["thread_cpu_s"].get<double>() - cpu_before;
  e.events = status["last_seq"];
  stop_seq = e.events;
  for (std::thread& t : readers) t.join();
  // The stop is seen by polling the status every 2 ms: a subscriber may have had the last
  // event before it, then the lag counts as 0.
  for (const Clock::time_point t : received) e.lag_s = std::max(e.lag_s, Seconds(t - stopped));
  e.complete = complete;
  return e;
}

}  // namespace

int main(int argc, char** argv) {
  int calls = 5000, repetitions = 5;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--calls") calls = std::max(100, std::atoi(argv[i + 1]));
    if (flag == "--repetitions") repetitions = std::max(1, std::atoi(argv[i + 1]));
  }
  char pattern[] = "/tmp/aex-service-bench-XXXXXX";
  const std::string dir = ::mkdtemp(pattern);
  aex::daemon::ServiceConfig config;
  config.state_dir = dir;
  config.scene_path = kScene;
  config.rules_dir = kSource + "/rules";
  config.plugin_dir = AEX_PLUGIN_DIR;
  config.token = "bench-token-0123456789";
  config.limits.max_connections = 200;
  {
    auto cell = aex::daemon::SimCell::Open(kScene, config.rules_dir + "/sensor_profiles.json");
    if (!cell.ok()) {
      std::fprintf(stderr, "%s\n", cell.status().message().c_str());
      return 1;
    }
    Populate(dir, (*cell)->name());
  }
  auto service = aex::daemon::Service::Start(config);
  if (!service.ok()) {
    std::fprintf(stderr, "%s\n", service.status().message().c_str());
    return 1;
  }
  asio::io_context io;
  auto server =
      aex::daemon::RpcServer::Listen(io, "127.0.0.1", 0, config.limits, (*service)->dispatcher(),
                                     [s = service->get()](aex::daemon::CallContext& c, size_t max) {
                                       return s->EventLines(c, max);
                                     });
  if (!server.ok()) {
    std::fprintf(stderr, "%s\n", server.status().message().c_str());
    return 1;
  }
  (*service)->set_on_change([s = server->get()] { s->Wake(); });
  std::thread io_thread([&] { io.run(); });
  const int port = (*server)->port();

  std::printf("service_bench: %d calls, median of %d repetitions\n\n", calls, repetitions);
  std::printf("%-22s %12s %12s %12s %12s %8s\n", "request", "aexd req/s", "line req/s", "aexd µs",
              "line µs", "ratio");
  {
    Peer auth(port);
    Call(auth, "auth", {{"token", config.token}});
  }
  double worst_ratio = 1e9;
  for (const auto& [name, method] : std::vector<std::pair<std::string, std::string>>{
           {"status", "status"}, {"objects (50 objects)", "objects"}}) {
    const std::string line = Request(method);
    std::vector<double> ours, theirs, ours_us, theirs_us;
    size_t reply = 0;
    for (int r = 0; r < repetitions; ++r) {
      const Rate a = RoundTrips(port, line, calls);
      reply = a.reply_bytes;
      LineServer echo(reply);
      const Rate b = RoundTrips(echo.port(), line, calls);
      ours.push_back(a.per_second);
      theirs.push_back(b.per_second);
      ours_us.push_back(a.median_us);
      theirs_us.push_back(b.median_us);
    }
    // The dispatcher alone, in this thread: what the request costs without the network.
    aex::daemon::CallContext context;
    const std::string bare = line.substr(0, line.size() - 1);
    const Clock::time_point start = Clock::now();
    for (int i = 0; i < calls; ++i) (void)(*service)->dispatcher().HandleLine(bare, context, {});
    const double handler_us = Seconds(Clock::now() - start) / calls * 1e6;
    std::printf(
        "%-22s %12.0f %12.0f %12.1f %12.1f %7.2fx   (%zu-byte replies; %.1f µs of it "
        "in the handler)\n",
        name.c_str(), Median(ours), Median(theirs), Median(ours_us), Median(theirs_us),
        Median(ours) / Median(theirs), reply, handler_us);
    worst_ratio = std::min(worst_ratio, Median(ours) / Median(theirs));
  }
  std::printf("aim: aexd >= 0.50x the line server's rate: %s\n\n",
              worst_ratio >= 0.5 ? "met" : "not met");

  Peer control(port);
  Call(control, "auth", {{"token", config.token}});
  std::printf("%-12s %14s %10s %10s %10s %10s\n", "subscribers", "explore cpu s", "growth",
              "wall s", "lag ms", "events");
  // The repetitions outside, the subscriber counts inside: a slower or faster spell of the
  // machine falls on every count alike, not on one.
  const std::vector<int> counts = {0, 1, 10, 100};
  std::vector<std::vector<double>> cpu(counts.size()), wall(counts.size()), lag(counts.size());
  std::vector<int64_t> events(counts.size(), 0);
  std::vector<bool> complete(counts.size(), true);
  for (int r = 0; r < repetitions; ++r) {
    for (size_t k = 0; k < counts.size(); ++k) {
      const Exploration e = Explore(port, control, counts[k]);
      cpu[k].push_back(e.thread_cpu_s);
      wall[k].push_back(e.wall_s);
      lag[k].push_back(e.lag_s * 1e3);
      events[k] = e.events;
      complete[k] = complete[k] && e.complete;
    }
  }
  const double baseline = Median(cpu[0]);
  double growth = 0;
  for (size_t k = 0; k < counts.size(); ++k) {
    growth = Median(cpu[k]) / baseline - 1;
    std::printf("%-12d %14.4f %+9.1f%% %10.3f %10.1f %10lld%s\n", counts[k], Median(cpu[k]),
                100 * growth, Median(wall[k]), Median(lag[k]), static_cast<long long>(events[k]),
                complete[k] ? "" : "  (A SUBSCRIBER MISSED EVENTS)");
  }
  std::printf(
      "aim: the exploration's processor time grows by under 10%% with 100 subscribers: %s\n",
      growth < 0.10 ? "met" : "not met");
  (*server)->Stop();
  io.stop();
  io_thread.join();
  service->reset();
  server->reset();
  std::filesystem::remove_all(dir);
  return 0;
}
