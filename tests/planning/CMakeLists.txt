# planning tests
