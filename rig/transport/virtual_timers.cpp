#include "rig/transport/virtual_timers.hpp"

#include <queue>
#include <vector>

namespace imurig::rig::detail {

namespace {

struct Entry {
  RigClock::time_point deadline;
  std::uint64_t order;
  std::weak_ptr<VirtualWait> wait;
  bool operator>(const Entry& other) const {
    return deadline != other.deadline ? deadline > other.deadline : order > other.order;
  }
};

struct Queue {
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> heap;
  std::uint64_t next_order = 0;
};

Queue& queue() {
  static Queue q;
  return q;
}

bool live(const Entry& e) {
  const auto w = e.wait.lock();
  return w && w->handler;
}

}  // namespace

void schedule_virtual_wait(RigClock::time_point deadline,
                           const std::shared_ptr<VirtualWait>& wait) {
  Queue& q = queue();
  q.heap.push(Entry{deadline, q.next_order++, wait});
}

std::size_t fire_due_virtual_waits() {
  Queue& q = queue();
  const auto now = RigClock::now();
  std::size_t fired = 0;
  while (!q.heap.empty() && q.heap.top().deadline <= now) {
    const Entry e = q.heap.top();
    q.heap.pop();
    if (const auto w = e.wait.lock(); w && w->handler) {
      complete_wait(*w, {});
      ++fired;
    }
  }
  return fired;
}

std::optional<RigClock::time_point> next_virtual_wait() {
  Queue& q = queue();
  while (!q.heap.empty() && !live(q.heap.top())) q.heap.pop();
  if (q.heap.empty()) return std::nullopt;
  return q.heap.top().deadline;
}

}  // namespace imurig::rig::detail
