# extract_block.awk - print the fenced block that opens with the line
# `fence` directly after the line `marker` (awk -v marker=... -v fence=...).
# Exits 1 unless there is exactly one, closed.
{ sub(/\r$/, "") }
inside && $0 == "```" { inside = 0; closed++; next }
inside { print; next }
$0 == fence && previous == marker { inside = 1; found++ }
{ previous = $0 }
END { exit (found == 1 && closed == 1) ? 0 : 1 }
