// file:PATH[?rate=R]: a recorded log replayed, paced by the UTC time of day its sentences carry.

#include "harbour/common/error.hpp"
#include "harbour/nav_io/line_splitter.hpp"
#include "sources_impl.hpp"

#include <cerrno>
#include <chrono>
#include <fcntl.h>
#include <unistd.h>
#include <vector>

namespace harbour::nav_io::detail {

namespace {

class file_source final : public source {
public:
    file_source(
        const file_url& url, line_callback on_line, status_callback on_status, source_options o)
        : source(to_string(source_url{url}), std::move(on_line), std::move(on_status), std::move(o))
        , url_(url)
        , lines_(std::max<std::size_t>(options().max_line_bytes, 1))
    {
        if (url_.rate > 0.0 && !options().seconds_of_day) {
            throw common::input_error(
                name() + ": a paced replay needs the sentences' time of day (rate=0 does not)");
        }
        // A log that is not there is the user's mistake, not an outage to wait out.
        fd_.reset(::open(url_.path.c_str(), O_RDONLY | O_CLOEXEC));
        if (!fd_) {
            throw common::input_error(
                name() + ": cannot open '" + url_.path + "': " + error_text(errno));
        }
    }
    ~file_source() override { stop(); }

private:
    using steady = std::chrono::steady_clock;

    // Waits until the line's recorded time, relative to the previous timed line, has come at
    // the replay's rate. False if stopped meanwhile.
    bool pace(std::string_view line)
    {
        if (url_.rate <= 0.0) {
            return true;
        }
        const auto t = options().seconds_of_day(line);
        if (!t) {
            return true; // no time of its own: it goes out with the previous sentence
        }
        const auto now = steady::now();
        if (!previous_s_) {
            due_ = now;
        } else {
            double dt = *t - *previous_s_;
            if (dt < -86400.0 + options().max_replay_gap_s) {
                dt += 86400.0; // past midnight
            }
            if (dt >= 0.0 && dt <= options().max_replay_gap_s) {
                due_ += std::chrono::duration_cast<steady::duration>(
                    std::chrono::duration<double>(dt / url_.rate));
            } else {
                due_ = now; // backwards or a gap: carry on without waiting, from here
            }
        }
        previous_s_ = *t;
        if (due_ > now) {
            return pause(std::chrono::ceil<std::chrono::milliseconds>(due_ - now));
        }
        return !stop_requested();
    }

    void run() override
    {
        report_up();
        std::vector<char> buf(std::max<std::size_t>(options().read_chunk_bytes, 1));
        bool stopped = false;
        const auto on_line = [&](std::string_view line) {
            if (stopped || !pace(line)) {
                stopped = true;
                return;
            }
            emit_line(line, nav::wall_clock::now());
        };
        while (!stop_requested() && !stopped) {
            const ssize_t n = ::read(fd_.get(), buf.data(), buf.size());
            if (n < 0) {
                if (errno == EINTR) {
                    continue;
                }
                report(source_event::end_of_source, "read error: " + error_text(errno));
                return;
            }
            if (n == 0) {
                lines_.flush(on_line);
                set_overlong_dropped(lines_.overlong_dropped());
                if (!stopped) {
                    report(source_event::end_of_source,
                        "end of file after " + std::to_string(lines_.lines()) + " lines");
                }
                return;
            }
            count_bytes(static_cast<std::size_t>(n));
            lines_.feed(std::string_view(buf.data(), static_cast<std::size_t>(n)), on_line);
            set_overlong_dropped(lines_.overlong_dropped());
        }
    }

    file_url url_;
    unique_fd fd_;
    line_splitter lines_;
    std::optional<double> previous_s_; // time of day of the previous timed sentence (s)
    steady::time_point due_{}; // when that sentence went out, on the replay's schedule
};

} // namespace

std::unique_ptr<source> make_file_source(
    const file_url& url, line_callback on_line, status_callback on_status, source_options o)
{
    return std::make_unique<file_source>(
        url, std::move(on_line), std::move(on_status), std::move(o));
}

} // namespace harbour::nav_io::detail
