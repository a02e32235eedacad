// The experience map (issue 9); being written.
