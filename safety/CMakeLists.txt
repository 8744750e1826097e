# Contact-mode supervisor, limits and safety metrics (issue: controllers).
