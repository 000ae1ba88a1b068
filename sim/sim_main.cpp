// sim_main.cpp: the simulated board. A Verilator harness for a top with the rtunit_top ports
// (clk, rst, uart_rx_i, uart_tx_o, idle_o, led_o[3:0]) that puts a bit-level 8N1 UART model on
// the pins and bridges it to one TCP client on 127.0.0.1, so the host opens the simulator with
// the same pyserial `socket://127.0.0.1:PORT` URL path it uses for the board's /dev/ttyUSB*.
//
// Build (host/rtunit/link/simulator.py does this):
//   verilator-cli --cc --exe --build -O3 -j 2 --top-module <top> --prefix Vtop -o Vsim
//     -GCLKS_PER_BIT=4 -CFLAGS -DSIM_CLKS_PER_BIT=4 --Mdir build/sim/<name> ... sim/sim_main.cpp
// The Verilated class is always `Vtop` (--prefix), so this file does not depend on the top's
// name. SIM_CLKS_PER_BIT, when defined, is the Verilated CLKS_PER_BIT; a different
// --clks-per-bit on the command line is refused.
//
// Run:
//   Vsim [--port N] [--clks-per-bit N] [--max-seconds S] [--stats FILE] [--poll-cycles N]
//        [--watch-stdin] [--vcd FILE] [--link-faults SPEC]
// It prints exactly one line `socket://127.0.0.1:PORT` on stdout when listening (everything
// else goes to stderr) and then serves one client at a time; a new client is accepted after
// the previous one disconnects, and the device keeps its state (like a board when the host
// reopens its serial port).
//
// Timing model: one loop iteration is one clock cycle (clk low, eval, clk high, eval). Bytes
// from the client are serialized back to back onto uart_rx_i (start bit, 8 data bits LSB first,
// stop bit, CLKS_PER_BIT cycles each). uart_tx_o is watched for a falling edge and sampled in
// the middle of each bit; a byte whose stop bit is low is a framing error (counted, dropped).
// Bytes the device sends while no client is connected are dropped (a board's TX pin does not
// wait for the host); bytes a client sent before disconnecting are still delivered.
//
// Efficiency: when idle_o is high, no received byte is waiting or being serialized, the TX
// deserializer is idle and uart_tx_o is high, nothing can change, so the harness blocks in
// poll() (up to 10 ms) instead of clocking; otherwise it runs clock cycles in a tight loop and
// services the socket (non-blocking) every --poll-cycles cycles. Client bytes are buffered on
// the harness side in both directions: a full TCP send buffer never loses a byte.
//
// Link faults: --link-faults drop=P,flip=P,dup=P,garbage=P,stall=MS,stall_rate=P,seed=S damages
// the byte streams in both directions between the socket and the UART model, so the device's
// own parser sees the damage (and the host's decoder sees damage the device did not cause).
// Each direction has its own random stream (xorshift64*, seeded from S and the direction) and
// decides per byte, independently: stall (with probability stall_rate, default 1e-4 when
// stall is given: the direction pauses for MS wall milliseconds before this byte; host ->
// device the device keeps clocking meanwhile, so its inter-byte timeout can fire), drop (the
// byte is lost), garbage (1..16 random bytes are inserted before it), flip (one random bit of
// it is inverted), dup (it is delivered twice). Host -> device the decision is made when the
// serializer starts the byte, device -> host when the sampler completes it. The counts of
// every kind go into the stats JSON ("faults": {...}).
//
// Stats: --stats FILE gets one JSON line at exit (SIGTERM, SIGINT, --max-seconds, $finish,
// stdin EOF with --watch-stdin) and whenever SIGUSR1 arrives: cycles simulated, wall seconds,
// seconds blocked idle, cycles per second of simulating time and of wall time, byte counters.

#include "Vtop.h"
#include "verilated.h"
#if VM_TRACE
#include "verilated_vcd_c.h"
#endif

#include <arpa/inet.h>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <memory>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <string>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>
#include <vector>

namespace {

volatile sig_atomic_t g_stop = 0;       // SIGTERM / SIGINT seen
volatile sig_atomic_t g_dump_stats = 0; // SIGUSR1 seen

void on_stop(int) { g_stop = 1; }
void on_usr1(int) { g_dump_stats = 1; }

double now_s() {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

[[noreturn]] void die(const std::string& msg) {
    std::fprintf(stderr, "sim: %s\n", msg.c_str());
    std::exit(2);
}

// A byte FIFO with a contiguous readable region (for send()); compacts lazily.
class ByteQueue {
  public:
    size_t size() const { return buf_.size() - head_; }
    bool empty() const { return head_ == buf_.size(); }
    const uint8_t* data() const { return buf_.data() + head_; }
    void push(const uint8_t* p, size_t n) { buf_.insert(buf_.end(), p, p + n); }
    void push(uint8_t b) { buf_.push_back(b); }
    uint8_t pop() { uint8_t b = buf_[head_++]; maybe_compact(); return b; }
    void consume(size_t n) { head_ += n; maybe_compact(); }
    void clear() { buf_.clear(); head_ = 0; }

  private:
    void maybe_compact() {
        if (head_ == buf_.size()) {
            buf_.clear();
            head_ = 0;
        } else if (head_ > 65536 && head_ * 2 > buf_.size()) {
            buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(head_));
            head_ = 0;
        }
    }
    std::vector<uint8_t> buf_;
    size_t head_ = 0;
};

// Host -> device: drives uart_rx_i, one 10-bit 8N1 frame per byte, back to back.
struct UartSerializer {
    unsigned cpb = 4;
    bool busy = false;
    unsigned frame = 0x3FF; // bit i is the line level during bit i (0 = start, 9 = stop)
    unsigned bit = 0;       // current bit 0..9
    unsigned cnt = 0;       // cycles already spent in the current bit
    // Line level for this cycle; starts the next byte from q when idle.
    uint8_t step(ByteQueue& q, uint64_t& sent) {
        if (!busy) {
            if (q.empty()) return 1;
            frame = (static_cast<unsigned>(q.pop()) << 1) | (1u << 9);
            bit = 0;
            cnt = 0;
            busy = true;
            ++sent;
        }
        uint8_t line = (frame >> bit) & 1u;
        if (++cnt == cpb) {
            cnt = 0;
            if (++bit == 10) busy = false; // the stop bit's last cycle is this one
        }
        return line;
    }
};

// Device -> host: samples uart_tx_o mid-bit after a falling edge.
struct UartDeserializer {
    unsigned cpb = 4;
    enum State { IDLE, BUSY, WAIT_HIGH } state = IDLE;
    unsigned cnt = 0;   // cycles since the first low cycle of the start bit
    unsigned bit = 0;   // next bit to sample, 0 = start .. 9 = stop
    unsigned shift = 0;
    uint64_t framing_errors = 0;
    // Feed the line level seen after this cycle's rising edge. Returns 0..255 for a completed
    // byte, -1 otherwise.
    int step(uint8_t line) {
        switch (state) {
        case IDLE:
            if (!line) {
                state = BUSY;
                cnt = 0;
                bit = 0;
                shift = 0;
                if (cpb / 2 == 0) return sample(line);
            }
            return -1;
        case BUSY:
            ++cnt;
            if (cnt == bit * cpb + cpb / 2) return sample(line);
            return -1;
        case WAIT_HIGH:
            if (line) state = IDLE;
            return -1;
        }
        return -1;
    }
    bool idle() const { return state == IDLE; }

  private:
    int sample(uint8_t line) {
        if (bit == 0) {
            if (line) { state = IDLE; return -1; } // glitch, not a start bit
        } else if (bit <= 8) {
            shift |= static_cast<unsigned>(line) << (bit - 1);
        } else {
            if (!line) { ++framing_errors; state = WAIT_HIGH; return -1; }
            state = IDLE;
            return static_cast<int>(shift);
        }
        ++bit;
        return -1;
    }
};

// Seeded byte-stream damage for one direction (see "Link faults" above).
struct LinkFaults {
    double drop = 0, flip = 0, dup = 0, garbage = 0, stall_rate = 0;
    double stall_s = 0;
    uint64_t seed = 1;
    bool any() const { return drop > 0 || flip > 0 || dup > 0 || garbage > 0 || stall_s > 0; }
};

class FaultInjector {
  public:
    uint64_t n_drop = 0, n_flip = 0, n_dup = 0, n_garbage = 0, n_stall = 0, n_bytes = 0;
    double hold_until = 0;   // wall time before which this direction is paused

    void configure(const LinkFaults& f, uint64_t stream) {
        f_ = f;
        s_ = f.seed * 0x9E3779B97F4A7C15ull + stream * 0xD1B54A32D192ED03ull + 1;
        if (!s_) s_ = 1;
    }
    bool active() const { return f_.any(); }
    bool held(double now) const { return now < hold_until; }
    // Decide the fate of byte b; appends what is delivered to out (0..18 bytes). Returns false
    // when a stall starts before b: b is not consumed and must be offered again later.
    bool apply(uint8_t b, double now, std::vector<uint8_t>& out) {
        if (f_.stall_s > 0 && !stall_done_ && chance(f_.stall_rate)) {
            ++n_stall;
            hold_until = now + f_.stall_s;
            stall_done_ = true;   // this byte goes through when the stall ends
            return false;
        }
        stall_done_ = false;
        ++n_bytes;
        if (chance(f_.drop)) { ++n_drop; return true; }
        if (chance(f_.garbage)) {
            ++n_garbage;
            unsigned k = 1 + static_cast<unsigned>(next() % 16);
            for (unsigned i = 0; i < k; ++i) out.push_back(static_cast<uint8_t>(next()));
        }
        if (chance(f_.flip)) { ++n_flip; b ^= static_cast<uint8_t>(1u << (next() % 8)); }
        out.push_back(b);
        if (chance(f_.dup)) { ++n_dup; out.push_back(b); }
        return true;
    }

  private:
    uint64_t next() {   // xorshift64*
        s_ ^= s_ >> 12;
        s_ ^= s_ << 25;
        s_ ^= s_ >> 27;
        return s_ * 0x2545F4914F6CDD1Dull;
    }
    bool chance(double p) { return p > 0 && (next() >> 11) * (1.0 / 9007199254740992.0) < p; }
    LinkFaults f_;
    uint64_t s_ = 1;
    bool stall_done_ = false;
};

LinkFaults parse_faults(const std::string& spec) {
    LinkFaults f;
    bool rate_given = false;
    size_t pos = 0;
    while (pos <= spec.size()) {
        size_t end = spec.find(',', pos);
        if (end == std::string::npos) end = spec.size();
        std::string item = spec.substr(pos, end - pos);
        pos = end + 1;
        if (item.empty()) { if (end == spec.size()) break; continue; }
        size_t eq = item.find('=');
        if (eq == std::string::npos) die("--link-faults: '" + item + "' is not KEY=VALUE");
        std::string k = item.substr(0, eq), v = item.substr(eq + 1);
        char* e = nullptr;
        double d = std::strtod(v.c_str(), &e);
        if (v.empty() || *e) die("--link-faults: bad number for " + k + ": " + v);
        bool prob = (k == "drop" || k == "flip" || k == "dup" || k == "garbage" || k == "stall_rate");
        if (prob && (d < 0 || d > 1)) die("--link-faults: " + k + " must be a probability 0..1");
        if (k == "drop") f.drop = d;
        else if (k == "flip") f.flip = d;
        else if (k == "dup") f.dup = d;
        else if (k == "garbage") f.garbage = d;
        else if (k == "stall_rate") { f.stall_rate = d; rate_given = true; }
        else if (k == "stall") {
            if (d < 0 || d > 60000) die("--link-faults: stall must be 0..60000 ms");
            f.stall_s = d * 1e-3;
        } else if (k == "seed") {
            if (d < 0) die("--link-faults: seed must be >= 0");
            f.seed = static_cast<uint64_t>(d);
        } else {
            die("--link-faults: unknown key '" + k + "' (drop, flip, dup, garbage, stall, "
                "stall_rate, seed)");
        }
        if (end == spec.size()) break;
    }
    if (f.stall_s > 0 && !rate_given) f.stall_rate = 1e-4;
    return f;
}

struct Options {
    int port = 0;
    long clks_per_bit = -1;
    double max_seconds = 0;
    std::string stats_path;
    std::string vcd_path;
    long poll_cycles = 2048;
    bool watch_stdin = false;
    LinkFaults faults;
};

Options parse_args(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        auto value = [&](const char* what) -> std::string {
            if (i + 1 >= argc) die(std::string("missing value after ") + what);
            return argv[++i];
        };
        auto number = [&](const char* what) -> double {
            std::string v = value(what);
            char* end = nullptr;
            double d = std::strtod(v.c_str(), &end);
            if (v.empty() || *end) die(std::string("bad number for ") + what + ": " + v);
            return d;
        };
        if (a == "--port") o.port = static_cast<int>(number("--port"));
        else if (a == "--clks-per-bit") o.clks_per_bit = static_cast<long>(number("--clks-per-bit"));
        else if (a == "--max-seconds") o.max_seconds = number("--max-seconds");
        else if (a == "--stats") o.stats_path = value("--stats");
        else if (a == "--vcd") o.vcd_path = value("--vcd");
        else if (a == "--poll-cycles") o.poll_cycles = static_cast<long>(number("--poll-cycles"));
        else if (a == "--watch-stdin") o.watch_stdin = true;
        else if (a == "--link-faults") o.faults = parse_faults(value("--link-faults"));
        else if (a == "-h" || a == "--help") {
            std::fprintf(stderr,
                         "usage: %s [--port N] [--clks-per-bit N] [--max-seconds S] [--stats FILE]"
                         " [--poll-cycles N] [--watch-stdin] [--vcd FILE]"
                         " [--link-faults drop=P,flip=P,dup=P,garbage=P,stall=MS,seed=S]\n", argv[0]);
            std::exit(0);
        } else if (a.rfind("+verilator", 0) == 0) {
            // Verilator runtime options are passed through to the context.
        } else {
            die("unknown option " + a + " (try --help)");
        }
    }
#ifdef SIM_CLKS_PER_BIT
    if (o.clks_per_bit < 0) o.clks_per_bit = SIM_CLKS_PER_BIT;
    if (o.clks_per_bit != SIM_CLKS_PER_BIT)
        die("--clks-per-bit " + std::to_string(o.clks_per_bit) + " does not match the Verilated "
            "CLKS_PER_BIT " + std::to_string(SIM_CLKS_PER_BIT));
#else
    if (o.clks_per_bit < 0) die("--clks-per-bit is required (binary built without SIM_CLKS_PER_BIT)");
#endif
    if (o.clks_per_bit < 2 || o.clks_per_bit > 65535) die("--clks-per-bit must be 2..65535");
    if (o.port < 0 || o.port > 65535) die("--port must be 0..65535");
    if (o.poll_cycles < 1) die("--poll-cycles must be >= 1");
    return o;
}

int set_nonblock(int fd) {
    int fl = fcntl(fd, F_GETFL, 0);
    return fl < 0 ? -1 : fcntl(fd, F_SETFL, fl | O_NONBLOCK);
}

class Harness {
  public:
    explicit Harness(const Options& opt, VerilatedContext* ctx)
        : opt_(opt), ctx_(ctx), top_(new Vtop{ctx, "top"}) {
        ser_.cpb = static_cast<unsigned>(opt.clks_per_bit);
        des_.cpb = static_cast<unsigned>(opt.clks_per_bit);
        inj_in_.configure(opt.faults, 1);
        inj_out_.configure(opt.faults, 2);
        faults_ = opt.faults.any();
    }

    int run() {
        listen_on();
        open_trace();
        t_start_ = now_s();
        reset();
        std::printf("socket://127.0.0.1:%d\n", port_);
        std::fflush(stdout);

        const uint64_t chunk = static_cast<uint64_t>(opt_.poll_cycles);
        while (!g_stop && !finished_) {
            // Clock in a tight loop until idle or the next socket check is due.
            uint64_t n = 0;
            while (n < chunk && !quiet()) {
                tick();
                ++n;
            }
            if (ctx_->gotFinish()) {
                std::fprintf(stderr, "sim: $finish after %llu cycles\n",
                             static_cast<unsigned long long>(cycles_));
                finished_ = true;
            }
            service(quiet() ? 10 : 0);
            if (g_dump_stats) {
                g_dump_stats = 0;
                write_stats();
            }
            if (opt_.max_seconds > 0 && now_s() - t_start_ >= opt_.max_seconds) break;
        }
        top_->final();
        write_stats();
#if VM_TRACE
        if (tfp_) tfp_->close();
#endif
        if (client_ >= 0) close(client_);
        if (listen_ >= 0) close(listen_);
        return 0;
    }

  private:
    // Nothing in flight anywhere: more clock cycles would change nothing observable.
    bool quiet() const {
        return top_->idle_o && !ser_.busy && rxq_.empty() && rxd_.empty() && des_.idle() &&
               top_->uart_tx_o;
    }

    void half_cycle(uint8_t clk) {
        top_->clk = clk;
        top_->eval();
        ctx_->timeInc(1);
#if VM_TRACE
        if (tfp_) tfp_->dump(ctx_->time());
#endif
    }

    // With link faults, bytes pass from rxq_ through the injector into rxd_ one at a time, as
    // the serializer needs them (a stall holds rxq_ while the device keeps clocking).
    void feed_faulty() {
        if (ser_.busy || !rxd_.empty() || rxq_.empty()) return;
        double now = now_s();
        if (inj_in_.held(now)) return;
        scratch_.clear();
        if (!inj_in_.apply(rxq_.data()[0], now, scratch_)) return;
        rxq_.pop();
        if (!scratch_.empty()) rxd_.push(scratch_.data(), scratch_.size());
    }

    void tick() {
        if (faults_) feed_faulty();
        top_->uart_rx_i = ser_.step(faults_ ? rxd_ : rxq_, bytes_to_dev_);
        half_cycle(0);
        half_cycle(1);
        ++cycles_;
        int b = des_.step(top_->uart_tx_o);
        if (b >= 0) {
            ++bytes_from_dev_;
            if (client_ < 0) {
                ++dropped_;
            } else if (faults_) {
                scratch_.clear();
                double now = now_s();
                if (!inj_out_.apply(static_cast<uint8_t>(b), now, scratch_))
                    inj_out_.apply(static_cast<uint8_t>(b), now, scratch_);  // after the stall
                if (!scratch_.empty()) txq_.push(scratch_.data(), scratch_.size());
            } else {
                txq_.push(static_cast<uint8_t>(b));
            }
        }
    }

    void reset() {
        top_->uart_rx_i = 1;
        top_->rst = 1;
        for (int i = 0; i < 16; ++i) {
            half_cycle(0);
            half_cycle(1);
            ++cycles_;
        }
        top_->rst = 0;
    }

    void listen_on() {
        listen_ = socket(AF_INET, SOCK_STREAM, 0);
        if (listen_ < 0) die(std::string("socket: ") + std::strerror(errno));
        int one = 1;
        setsockopt(listen_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_port = htons(static_cast<uint16_t>(opt_.port));
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK); // 127.0.0.1 only
        if (bind(listen_, reinterpret_cast<sockaddr*>(&a), sizeof a) < 0)
            die("bind 127.0.0.1:" + std::to_string(opt_.port) + ": " + std::strerror(errno));
        if (listen(listen_, 4) < 0) die(std::string("listen: ") + std::strerror(errno));
        socklen_t len = sizeof a;
        getsockname(listen_, reinterpret_cast<sockaddr*>(&a), &len);
        port_ = ntohs(a.sin_port);
        set_nonblock(listen_);
    }

    void open_trace() {
        if (opt_.vcd_path.empty()) return;
#if VM_TRACE
        ctx_->traceEverOn(true);
        tfp_.reset(new VerilatedVcdC);
        top_->trace(tfp_.get(), 99);
        tfp_->open(opt_.vcd_path.c_str());
#else
        die("--vcd needs a binary built with --trace");
#endif
    }

    void drop_client(const char* why) {
        std::fprintf(stderr, "sim: client disconnected (%s)\n", why);
        close(client_);
        client_ = -1;
        txq_.clear(); // nobody to send to; bytes already received are still delivered
    }

    // Non-blocking socket work; if wait_ms > 0, first block in poll() until something happens.
    void service(int wait_ms) {
        bool tx_held = faults_ && inj_out_.held(now_s());
        if (wait_ms > 0) {
            pollfd fds[2];
            int nfds = 0;
            if (tx_held) wait_ms = 1;   // wake up when the stall may be over
            if (client_ >= 0) {
                bool want_out = !txq_.empty() && !tx_held;
                fds[nfds++] = {client_, static_cast<short>(POLLIN | (want_out ? POLLOUT : 0)), 0};
            } else {
                fds[nfds++] = {listen_, POLLIN, 0};
            }
            if (opt_.watch_stdin && !stdin_closed_) fds[nfds++] = {0, POLLIN, 0};
            double t0 = now_s();
            poll(fds, static_cast<nfds_t>(nfds), wait_ms);
            idle_s_ += now_s() - t0;
        }
        if (opt_.watch_stdin && !stdin_closed_) check_stdin();
        if (client_ < 0) {
            int c = accept(listen_, nullptr, nullptr);
            if (c >= 0) {
                set_nonblock(c);
                int one = 1;
                setsockopt(c, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
                client_ = c;
                ++connections_;
                std::fprintf(stderr, "sim: client connected\n");
            }
        }
        if (client_ < 0) return;
        // Receive (bounded so a runaway client sees TCP backpressure, not unbounded memory).
        uint8_t buf[65536];
        while (rxq_.size() < (1u << 20)) {
            ssize_t r = recv(client_, buf, sizeof buf, 0);
            if (r > 0) {
                rxq_.push(buf, static_cast<size_t>(r));
                bytes_from_host_ += static_cast<uint64_t>(r);
                continue;
            }
            if (r == 0) { drop_client("EOF"); return; }
            if (errno == EINTR) continue;
            if (errno != EAGAIN && errno != EWOULDBLOCK) { drop_client(std::strerror(errno)); return; }
            break;
        }
        // Send what the device produced; keep the rest for later.
        while (!txq_.empty() && !tx_held) {
            ssize_t w = send(client_, txq_.data(), txq_.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
            if (w > 0) {
                txq_.consume(static_cast<size_t>(w));
                bytes_to_host_ += static_cast<uint64_t>(w);
                continue;
            }
            if (w < 0 && errno == EINTR) continue;
            if (w < 0 && errno != EAGAIN && errno != EWOULDBLOCK) { drop_client(std::strerror(errno)); return; }
            break;
        }
    }

    void check_stdin() {
        pollfd p{0, POLLIN, 0};
        if (poll(&p, 1, 0) <= 0) return;
        char b[256];
        ssize_t r = read(0, b, sizeof b);
        if (r == 0 || (r < 0 && errno != EINTR && errno != EAGAIN)) {
            stdin_closed_ = true;
            std::fprintf(stderr, "sim: stdin closed, exiting\n");
            g_stop = 1;
        }
    }

    void write_stats() {
        if (opt_.stats_path.empty()) return;
        double wall = now_s() - t_start_;
        double busy = wall - idle_s_;
        double c = static_cast<double>(cycles_);
        std::string tmp = opt_.stats_path + ".tmp";
        FILE* f = std::fopen(tmp.c_str(), "w");
        if (!f) {
            std::fprintf(stderr, "sim: cannot write %s: %s\n", tmp.c_str(), std::strerror(errno));
            return;
        }
        std::fprintf(f,
                     "{\"cycles\": %llu, \"wall_seconds\": %.6f, \"idle_seconds\": %.6f, "
                     "\"cycles_per_second\": %.1f, \"cycles_per_wall_second\": %.1f, "
                     "\"clks_per_bit\": %ld, \"bytes_from_host\": %llu, \"bytes_to_device\": %llu, "
                     "\"bytes_from_device\": %llu, \"bytes_to_host\": %llu, \"bytes_dropped\": %llu, "
                     "\"framing_errors\": %llu, \"connections\": %llu, \"faults\": {%s, %s}}\n",
                     static_cast<unsigned long long>(cycles_), wall, idle_s_,
                     busy > 0 ? c / busy : 0.0, wall > 0 ? c / wall : 0.0, opt_.clks_per_bit,
                     static_cast<unsigned long long>(bytes_from_host_),
                     static_cast<unsigned long long>(bytes_to_dev_),
                     static_cast<unsigned long long>(bytes_from_dev_),
                     static_cast<unsigned long long>(bytes_to_host_),
                     static_cast<unsigned long long>(dropped_),
                     static_cast<unsigned long long>(des_.framing_errors),
                     static_cast<unsigned long long>(connections_),
                     fault_json("to_device", inj_in_).c_str(), fault_json("to_host", inj_out_).c_str());
        std::fclose(f);
        if (std::rename(tmp.c_str(), opt_.stats_path.c_str()) != 0)
            std::fprintf(stderr, "sim: cannot rename %s: %s\n", tmp.c_str(), std::strerror(errno));
    }

    static std::string fault_json(const char* name, const FaultInjector& f) {
        char b[320];
        std::snprintf(b, sizeof b,
                      "\"%s\": {\"bytes\": %llu, \"drop\": %llu, \"flip\": %llu, \"dup\": %llu, "
                      "\"garbage\": %llu, \"stall\": %llu}", name,
                      static_cast<unsigned long long>(f.n_bytes),
                      static_cast<unsigned long long>(f.n_drop),
                      static_cast<unsigned long long>(f.n_flip),
                      static_cast<unsigned long long>(f.n_dup),
                      static_cast<unsigned long long>(f.n_garbage),
                      static_cast<unsigned long long>(f.n_stall));
        return b;
    }

    const Options opt_;
    VerilatedContext* ctx_;
    std::unique_ptr<Vtop> top_;
#if VM_TRACE
    std::unique_ptr<VerilatedVcdC> tfp_;
#endif
    UartSerializer ser_;
    UartDeserializer des_;
    ByteQueue rxq_, txq_, rxd_;   // rxd_: rxq_ after the fault injector
    FaultInjector inj_in_, inj_out_;
    bool faults_ = false;
    std::vector<uint8_t> scratch_;
    int listen_ = -1, client_ = -1, port_ = 0;
    bool finished_ = false, stdin_closed_ = false;
    double t_start_ = 0, idle_s_ = 0;
    uint64_t cycles_ = 0, bytes_from_host_ = 0, bytes_to_dev_ = 0, bytes_from_dev_ = 0;
    uint64_t bytes_to_host_ = 0, dropped_ = 0, connections_ = 0;
};

} // namespace

int main(int argc, char** argv) {
    Options opt = parse_args(argc, argv);

    struct sigaction sa{};
    sa.sa_handler = on_stop;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0; // no SA_RESTART: poll() returns early on a signal
    sigaction(SIGTERM, &sa, nullptr);
    sigaction(SIGINT, &sa, nullptr);
    sa.sa_handler = on_usr1;
    sigaction(SIGUSR1, &sa, nullptr);
    signal(SIGPIPE, SIG_IGN);

    auto ctx = std::make_unique<VerilatedContext>();
    ctx->commandArgs(argc, argv);
    Harness h(opt, ctx.get());
    return h.run();
}
