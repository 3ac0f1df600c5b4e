# The teaching GUI (Dear ImGui over GLFW + OpenGL 3) arrives with its own issue; nothing is built
# here yet.
