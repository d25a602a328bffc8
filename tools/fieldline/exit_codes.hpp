#pragma once
// The command's exit codes, documented in the README and in `fieldline --help`.
namespace fieldline::cli {
inline constexpr int kExitOk = 0;
inline constexpr int kExitUsage = 2;  ///< bad flags, bad config file or parameter out of range
inline constexpr int kExitInput =
    3;  ///< at least one input image or video could not be read or used (a damaged video: after its good frames)
inline constexpr int kExitInternal = 4;  ///< a bug: an unexpected exception
inline constexpr int kExitOutput = 5;    ///< an output file or folder could not be written
/// Ctrl-C (SIGINT) or SIGTERM: stopped after the current frames; every output written is whole.
inline constexpr int kExitInterrupted = 130;
}  // namespace fieldline::cli
