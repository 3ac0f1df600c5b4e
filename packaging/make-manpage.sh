#!/usr/bin/env bash
# Writes saccade(1) from the program's own help texts: `saccade --help` and every subcommand's
# `--help` (nested ones too, such as `saccade db list`), so the manual and the program cannot
# disagree. Fails if any subcommand's --help fails.
#   packaging/make-manpage.sh SACCADE_EXECUTABLE OUT.1 VERSION
set -euo pipefail
exe="$1"
out="$2"
version="$3"

help_of() { (exec -a saccade "$exe" "$@" --help); }

# The subcommands listed in a help text: the lines after "Subcommands:" that start with a name.
subcommands_in() { awk '/^Subcommands:/ {on = 1; next} on && /^  [a-z][a-z0-9-]* / {print $1}'; }

# troff: escape backslashes, and lines that start with a dot or an apostrophe.
escape() { sed -e 's/\\/\\e/g' -e "s/^\\([.']\\)/\\\\\\&\\1/"; }

section() {
  local -a path=("$@")
  local text
  text=$(help_of "${path[@]}")
  echo ".SS \"saccade ${path[*]}\""
  echo ".nf"
  printf '%s\n' "$text" | escape
  echo ".fi"
  local sub
  for sub in $(printf '%s\n' "$text" | subcommands_in); do
    section "${path[@]}" "$sub"
  done
}

top=$(help_of)
{
  echo ".TH SACCADE 1 \"\" \"saccade $version\" \"User Commands\""
  echo ".SH NAME"
  echo "saccade \\- teach a foveated stereo robot head new objects, and recognise them"
  echo ".SH SYNOPSIS"
  echo ".B saccade"
  echo "[\\fIOPTIONS\\fR] [\\fICOMMAND\\fR [\\fIOPTIONS\\fR]]"
  echo ".SH DESCRIPTION"
  echo "A robot head with peripheral (wide) and foveal (narrow) stereo cameras forms object hypotheses"
  echo "in its peripheral views, looks at one, asks a teacher to move the object, keeps the features that"
  echo "moved with it, and recognises the object afterwards. Without a command, or with"
  echo ".BR gui ,"
  echo "it opens the teaching program's window on a simulated head; the other commands run without a window."
  echo ".PP"
  echo ".nf"
  printf '%s\n' "$top" | escape
  echo ".fi"
  echo ".SH COMMANDS"
  for sub in $(printf '%s\n' "$top" | subcommands_in); do
    section "$sub"
  done
  cat <<'TROFF'
.SH ENVIRONMENT
.TP
.B SACCADE_DATA_DIR
The directory of the real data (ycb/, coil-100/, middlebury/, opencv-stereo-calib/) that scenes
refer to as \fBdata:\fR\fIpath\fR.
.TP
.B SACCADE_ASSETS_DIR
The head description and scenes; by default /usr/share/saccade/assets (see \fBsaccade \-\-version\fR).
.TP
.B XDG_DATA_HOME
The object database is \fI$XDG_DATA_HOME/saccade/objects.db\fR (~/.local/share/saccade/objects.db) unless \fB\-\-db\fR is given.
.TP
.B DISPLAY
Rendering the simulated head and the window need an X display (\fBxvfb\-run \-a\fR on a headless machine).
.SH FILES
.TP
.I /usr/share/saccade/assets/head/
The simulated head: URDF and OpenCV calibration files.
.TP
.I /usr/share/saccade/assets/scenes/
The scenes the simulator opens by default.
.TP
.I /usr/lib/udev/rules.d/70-saccade.rules
Gives the user at the desk access to the Pololu Maestro head controllers.
.SH EXIT STATUS
0 on success; 1 when a command fails, with a message that names the file or device and the problem.
TROFF
} >"$out"
