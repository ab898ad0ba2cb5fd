// A shared library without the registration symbols: loading it as a plugin must fail clearly.
extern "C" int singularis_test_not_a_plugin() { return 42; }
