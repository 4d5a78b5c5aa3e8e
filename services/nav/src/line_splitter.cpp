#include "harbour/nav_io/line_splitter.hpp"

#include <algorithm>
#include <stdexcept>

namespace harbour::nav_io {

line_splitter::line_splitter(std::size_t max_line_bytes)
    : max_(max_line_bytes)
{
    if (max_ == 0) {
        throw std::invalid_argument("line_splitter: max_line_bytes must be at least 1");
    }
    partial_.reserve(max_ + 1);
}

void line_splitter::emit(const line_handler& on_line)
{
    if (discarding_) {
        ++overlong_;
        discarding_ = false;
        partial_.clear();
        return;
    }
    std::string_view line = partial_;
    if (!line.empty() && line.back() == '\r') {
        line.remove_suffix(1);
    }
    if (!line.empty()) {
        ++lines_;
        on_line(line);
    }
    partial_.clear();
}

void line_splitter::feed(std::string_view bytes, const line_handler& on_line)
{
    while (!bytes.empty()) {
        const auto lf = bytes.find('\n');
        const auto piece = bytes.substr(0, lf);
        if (!discarding_) {
            // One byte more than the bound is kept, for the CR that may precede the LF.
            if (partial_.size() + piece.size() > max_ + 1) {
                discarding_ = true;
                partial_.clear();
            } else {
                partial_.append(piece);
            }
        }
        if (lf == std::string_view::npos) {
            return;
        }
        if (!discarding_ && partial_.size() == max_ + 1 && partial_.back() != '\r') {
            discarding_ = true; // exactly one byte too long, and no CR to account for it
        }
        emit(on_line);
        bytes.remove_prefix(lf + 1);
    }
}

void line_splitter::flush(const line_handler& on_line)
{
    if (!discarding_ && partial_.size() == max_ + 1 && partial_.back() != '\r') {
        discarding_ = true;
    }
    if (discarding_ || !partial_.empty()) {
        emit(on_line);
    }
}

void line_splitter::reset()
{
    if (discarding_) {
        ++overlong_;
    }
    partial_.clear();
    discarding_ = false;
}

} // namespace harbour::nav_io
