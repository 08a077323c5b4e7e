/* libfann 2.2 doing what `annloc nn train` and `annloc nn test` do, as one
 * process each, so whole jobs can be timed against each other:
 *
 *   fann_peer init IN HIDDEN OUT NET      3-layer net, SIGMOID_SYMMETRIC on
 *                                         both layers, weights U[-0.1, 0.1]
 *                                         from srand(1); saved to NET
 *   fann_peer train DATA INIT EPOCHS OUT  reads DATA (.data) and INIT (.net),
 *                                         RPROP for EPOCHS epochs, saves OUT
 *   fann_peer test NET DATA               prints FANN's MSE of NET on DATA
 *
 * Exit 2 on a usage or file error. */
#include <floatfann.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int Usage(void) {
  fprintf(stderr,
          "usage: fann_peer init IN HIDDEN OUT NET | train DATA INIT EPOCHS OUT | test NET "
          "DATA\n");
  return 2;
}

int main(int argc, char** argv) {
  if (argc == 6 && !strcmp(argv[1], "init")) {
    struct fann* ann = fann_create_standard(3, atoi(argv[2]), atoi(argv[3]), atoi(argv[4]));
    if (!ann) return 2;
    fann_set_activation_function_hidden(ann, FANN_SIGMOID_SYMMETRIC);
    fann_set_activation_function_output(ann, FANN_SIGMOID_SYMMETRIC);
    srand(1);
    fann_randomize_weights(ann, -0.1f, 0.1f);
    const int bad = fann_save(ann, argv[5]);
    fann_destroy(ann);
    return bad ? 2 : 0;
  }
  if (argc == 6 && !strcmp(argv[1], "train")) {
    struct fann_train_data* data = fann_read_train_from_file(argv[2]);
    struct fann* ann = fann_create_from_file(argv[3]);
    if (!data || !ann) return 2;
    fann_set_training_algorithm(ann, FANN_TRAIN_RPROP);
    const int epochs = atoi(argv[4]);
    float mse = 0;
    for (int e = 0; e < epochs; ++e) mse = fann_train_epoch(ann, data);
    const int bad = fann_save(ann, argv[5]);
    printf("MSE(FANN) %.9g\n", mse);
    fann_destroy_train(data);
    fann_destroy(ann);
    return bad ? 2 : 0;
  }
  if (argc == 4 && !strcmp(argv[1], "test")) {
    struct fann* ann = fann_create_from_file(argv[2]);
    struct fann_train_data* data = fann_read_train_from_file(argv[3]);
    if (!data || !ann) return 2;
    printf("%.9g\n", fann_test_data(ann, data));
    fann_destroy_train(data);
    fann_destroy(ann);
    return 0;
  }
  return Usage();
}
