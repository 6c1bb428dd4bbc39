# extract_example.awk - print the README's embedding example: the one fenced
# block that opens with the line ```c directly after the line
# <!-- embedding-example -->. Exits 1 unless there is exactly one, closed.
{ sub(/\r$/, "") }
inside && $0 == "```" { inside = 0; closed++; next }
inside { print; next }
$0 == "```c" && previous == "<!-- embedding-example -->" { inside = 1; found++ }
{ previous = $0 }
END { exit (found == 1 && closed == 1) ? 0 : 1 }
