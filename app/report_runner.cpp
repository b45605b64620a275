#include "report_runner.hpp"

#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "maif/atomic_file.hpp"
#include "report_jobs.hpp"
#include "report_store.hpp"

namespace maif::app {
namespace {
namespace fs = std::filesystem;

void run_one(const ReportPlan& plan, const fs::path& dir, std::size_t index, const std::string& model) {
  const JobSpec& spec = plan.jobs[index];
  const nlohmann::ordered_json result = run_job(spec, job_fingerprint(spec, model));
  // rename_only: a kill cannot leave a half file under the job's name; a power cut may lose the last jobs,
  // which --resume then recomputes.
  write_file_atomically(job_path(dir, spec), result.dump() + "\n", FileSync::rename_only);
}

std::string duration(double s) {
  char text[32];
  const long t = static_cast<long>(s + 0.5);
  if (t >= 3600) std::snprintf(text, sizeof text, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else std::snprintf(text, sizeof text, "%ldm%02lds", t / 60, t % 60);
  return text;
}

class Progress {
 public:
  Progress(double total_cost, std::size_t total, bool enabled)
      : total_cost_(total_cost), total_(total), enabled_(enabled), tty_(isatty(STDERR_FILENO) != 0),
        start_(std::chrono::steady_clock::now()) {
    draw();
  }
  void done(double cost) {
    done_cost_ += cost;
    ++done_;
    draw();
  }
  double elapsed() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
  void finish() {
    if (enabled_ && tty_) std::fprintf(stderr, "\n");
  }

 private:
  void draw() {
    if (!enabled_ || total_ == 0) return;
    const double fraction = total_cost_ > 0 ? done_cost_ / total_cost_ : 1.0;
    const int decile = static_cast<int>(fraction * 10.0);
    if (!tty_ && decile == last_decile_ && done_ != total_) return;
    last_decile_ = decile;
    const int width = 30, filled = static_cast<int>(fraction * width);
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(width, '-');
    const double t = elapsed();
    const std::string eta = done_cost_ > 0 ? duration(t * (total_cost_ - done_cost_) / done_cost_) : "?";
    std::fprintf(stderr, "%sreport: [%s] %3d%% %zu/%zu jobs, %s elapsed, ETA %s%s", tty_ ? "\r" : "", bar.c_str(),
                 static_cast<int>(fraction * 100.0), done_, total_, duration(t).c_str(), eta.c_str(), tty_ ? "  " : "\n");
    std::fflush(stderr);
  }
  double total_cost_, done_cost_ = 0.0;
  std::size_t total_, done_ = 0;
  bool enabled_, tty_;
  int last_decile_ = -1;
  std::chrono::steady_clock::time_point start_;
};

bool read_u32(int fd, std::uint32_t& value) {
  unsigned char* p = reinterpret_cast<unsigned char*>(&value);
  std::size_t got = 0;
  while (got < sizeof value) {
    const ssize_t r = ::read(fd, p + got, sizeof value - got);
    if (r == 0) return false;
    if (r < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    got += static_cast<std::size_t>(r);
  }
  return true;
}

void write_u32(int fd, std::uint32_t value) {
  // Four bytes, below PIPE_BUF: atomic, so messages of several writers never interleave.
  while (::write(fd, &value, sizeof value) < 0)
    if (errno != EINTR) throw std::runtime_error(std::string("report: pipe write failed: ") + std::strerror(errno));
}

constexpr std::uint32_t kFailed = 0xffffffffu;

}  // namespace

RunCounts run_report_jobs(const ReportPlan& plan, const fs::path& dir, const std::vector<std::size_t>& jobs, int workers,
                          bool progress) {
  if (workers < 1 || workers > 256) throw std::invalid_argument("--jobs must be in [1, 256]");
  const std::string model = model_hash();
  RunCounts counts;
  std::vector<std::size_t> pending;
  double total_cost = 0;
  for (std::size_t i : jobs) {
    if (load_job(dir, plan.jobs[i], job_fingerprint(plan.jobs[i], model))) {
      ++counts.reused;
    } else {
      pending.push_back(i);
      total_cost += plan.jobs[i].cost();
    }
  }
  Progress bar(total_cost, pending.size(), progress);
  if (workers == 1 || pending.size() <= 1) {
    for (std::size_t i : pending) {
      run_one(plan, dir, i, model);
      ++counts.ran;
      bar.done(plan.jobs[i].cost());
    }
    bar.finish();
    counts.wall_time_s = bar.elapsed();
    return counts;
  }

  // The job queue: every pending index written up front (4 bytes each; a pipe holds 64 KiB, so up to
  // 16384 jobs are queued without blocking, more are fed as workers drain it).
  int queue[2], results[2];
  if (::pipe(queue) != 0 || ::pipe(results) != 0) throw std::runtime_error("report: cannot create pipes");
  std::fflush(nullptr);
  std::vector<pid_t> children;
  const int count = std::min<int>(workers, static_cast<int>(pending.size()));
  for (int w = 0; w < count; ++w) {
    const pid_t pid = ::fork();
    if (pid < 0) throw std::runtime_error("report: fork failed");
    if (pid == 0) {
      // A worker dies with the run: a killed parent must not leave workers draining the queue.
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() == 1) ::_exit(1);
      ::close(queue[1]);
      ::close(results[0]);
      std::uint32_t index;
      int status = 0;
      while (read_u32(queue[0], index)) {
        try {
          run_one(plan, dir, index, model);
          write_u32(results[1], index);
        } catch (const std::exception& e) {
          std::fprintf(stderr, "\nmaif: error: report job %s: %s\n", plan.jobs[index].key.c_str(), e.what());
          write_u32(results[1], kFailed);
          status = 1;
          break;
        }
      }
      std::fflush(nullptr);
      ::_exit(status);
    }
    children.push_back(pid);
  }
  ::close(queue[0]);
  ::close(results[1]);
  std::size_t fed = 0;
  auto feed = [&](std::size_t up_to) {
    for (; fed < pending.size() && fed < up_to; ++fed) write_u32(queue[1], static_cast<std::uint32_t>(pending[fed]));
  };
  feed(16000);
  if (fed == pending.size()) ::close(queue[1]);
  bool failed = false;
  std::uint32_t message;
  while (read_u32(results[0], message)) {
    if (message == kFailed) {
      failed = true;
      break;
    }
    ++counts.ran;
    bar.done(plan.jobs[message].cost());
    if (fed < pending.size()) {
      feed(fed + 1);
      if (fed == pending.size()) ::close(queue[1]);
    }
  }
  if (failed && fed < pending.size()) ::close(queue[1]);
  if (failed) {
    for (pid_t pid : children) ::kill(pid, SIGTERM);
  }
  ::close(results[0]);
  for (pid_t pid : children) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) failed = true;
  }
  bar.finish();
  counts.wall_time_s = bar.elapsed();
  if (failed || counts.ran != pending.size())
    throw std::runtime_error("report: a job failed; the finished ones are kept (rerun with --resume)");
  return counts;
}

}  // namespace maif::app
