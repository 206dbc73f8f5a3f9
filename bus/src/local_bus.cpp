#include "boogie/bus/local_bus.hpp"

#include <algorithm>
#include <deque>
#include <stdexcept>

#include "boogie/bus/candump_log.hpp"
#include "virtual_wire.hpp"

namespace boogie::bus {

struct LocalBus::Bus {
  BusSpec spec;
  std::vector<LocalPort*> ports;
  LockStepClock clock;
  VirtualBusStats stats;
  std::unique_ptr<CandumpLog> log;
};

class LocalBus::LocalPort final : public Port {
 public:
  LocalPort(LocalBus& owner, std::size_t bus) : owner_(owner), bus_(*owner.buses_.at(bus)), index_(bus) { bus_.ports.push_back(this); }
  ~LocalPort() override { bus_.ports.erase(std::remove(bus_.ports.begin(), bus_.ports.end(), this), bus_.ports.end()); }

  void send(const can::Frame& f) override { carry(f, false, false); }
  void forward(const Received& r) override { carry(r.frame, r.withheld, r.late); }

  bool receive(Received& r, int) override {  // nothing can arrive while this thread waits: never waits
    if (inbox_.empty()) return false;
    r = inbox_.front();
    inbox_.pop_front();
    return true;
  }
  int fd() const override { return -1; }
  std::string name() const override { return "local:" + std::to_string(index_); }

 private:
  void carry(const can::Frame& frame, bool withheld, bool late) {
    can::Frame f = frame;
    f.fd = bus_.spec.kind == BusKind::kFd;  // an FD bus's nodes send FD frames
    if (!can::valid_length(f.len, f.fd)) throw std::runtime_error(name() + ": a frame of " + std::to_string(f.len) + " bytes");
    const std::uint64_t start = bus_.clock.carry(to_wire(f), bus_.spec, owner_.tick_period_ns_);
    bus_.stats.add(f.id, start, bus_.clock.now_ns);
    if (bus_.log && !withheld) bus_.log->write(f, bus_.clock.now_ns);
    Received r;
    r.frame = f;
    r.t_ns = bus_.clock.now_ns;
    r.withheld = withheld;
    r.late = late;
    for (LocalPort* p : bus_.ports) {
      if (p != this) p->inbox_.push_back(r);
    }
    ++bus_.stats.settled;
  }

  LocalBus& owner_;
  Bus& bus_;
  std::size_t index_;
  std::deque<Received> inbox_;
};

LocalBus::LocalBus(const std::vector<BusSpec>& specs, std::uint64_t tick_period_ns) : tick_period_ns_(tick_period_ns) {
  if (specs.empty()) throw std::invalid_argument("local bus: at least one bus");
  for (const BusSpec& s : specs) {
    buses_.push_back(std::make_unique<Bus>());
    buses_.back()->spec = s;
  }
}

LocalBus::~LocalBus() = default;

std::unique_ptr<Port> LocalBus::attach(std::size_t bus) { return std::make_unique<LocalPort>(*this, bus); }

const VirtualBusStats& LocalBus::stats(std::size_t bus) const { return buses_.at(bus)->stats; }

void LocalBus::log_to(std::size_t bus, const std::string& path, const std::string& iface) {
  buses_.at(bus)->log = std::make_unique<CandumpLog>(path, iface);
}

std::uint64_t LocalBus::close_log(std::size_t bus) {
  Bus& b = *buses_.at(bus);
  if (!b.log) return 0;
  const std::uint64_t lines = b.log->close();
  b.log.reset();
  return lines;
}

}  // namespace boogie::bus
