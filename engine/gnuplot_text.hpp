#pragma once
// Text that goes into a gnuplot script. gnuplot runs backquoted text through a shell, also
// inside double quotes, expands @macros and evaluates system(...) in expressions, and a newline
// or a backslash-continued line in a string starts a command of its own. Every string of a
// script the program writes (titles, labels, series names, file names) is therefore emitted as
// a single-quoted literal: inside single quotes gnuplot substitutes nothing (no backquotes, no
// macros, no backslash escapes), a quote is written twice, and control characters (newlines
// included) become spaces, so the text can never end the literal or the line.
// Domain-free: it knows gnuplot's quoting, nothing of figures.
// What it implements is defined in docs/safety.md ("No shell, and no command through figure text").
#include <string>
#include <string_view>

namespace engine {

// `text` as a single-quoted gnuplot string literal: 'it''s' for it's.
std::string gnuplot_string(std::string_view text);

// `text` fit for the rest of a '#' comment line: control characters become spaces and a
// trailing backslash (which would continue the comment onto the next line) is dropped.
std::string gnuplot_comment(std::string_view text);

// The first thing in `script` through which gnuplot could run a command or read from one, or ""
// when there is none. Outside single-quoted literals: a backquote, a double quote, a macro
// '@', a '!' shell line, the words system, load, call, eval, pipe or shell; an unterminated
// literal; inside a literal: a control character; a file name literal (after plot, replot,
// set output, or a ',' of a plot) that starts with '<' or '|' (a pipe from or to a command).
// The check of the fuzz target and the tests; the scripts the program writes pass it.
std::string gnuplot_script_risk(std::string_view script);

// `script` with the content of every single-quoted literal removed (each becomes '') and of
// every comment (each becomes #): two
// scripts with the same skeleton differ only inside their literals.
std::string gnuplot_skeleton(std::string_view script);

}  // namespace engine
