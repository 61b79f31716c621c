# ml/: LibTorch models, training, sampling, metrics. Only ml/ sources include
# <torch/torch.h>; its public headers expose no torch types.
find_package(Torch REQUIRED)
set(AINB_ML_SOURCES runtime.cpp safetensors.cpp nn.cpp kernels.cpp ainb_vae.cpp checkpoint.cpp train_vae.cpp mdm.cpp train_mdm.cpp predictor.cpp sampler.cpp train_sampler.cpp train_common.cpp windows.cpp recognizer.cpp metrics.cpp stats.cpp eval_cell.cpp transition_model.cpp evaluate.cpp eval_tables.cpp eval_prediction.cpp wat.cpp rmi.cpp torch_fk.cpp contact_head.cpp contact_eval.cpp distill_windows.cpp stance_root.cpp)
if(NOT AINB_TRAINING_ONLY)
  list(APPEND AINB_ML_SOURCES bench_models.cpp)  # writes .glb
endif()
add_library(ainb_ml STATIC ${AINB_ML_SOURCES})
target_include_directories(ainb_ml PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(ainb_ml SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
target_link_libraries(ainb_ml PUBLIC ainb_motion PRIVATE ${TORCH_LIBRARIES})
target_compile_options(ainb_ml PRIVATE ${AINB_WARNINGS})
# ml/ is compiled with OpenMP, LibTorch's own intra-op runtime:
# at::parallel_for is a header template that runs serially in a file built
# without -fopenmp (ml/kernels.h's batched products rely on it forking).
# The products multiply with oneDNN, which LibTorch links, when found (else
# with the BLAS LibTorch links, else with LibTorch's own product).
find_package(OpenMP REQUIRED)
target_link_libraries(ainb_ml PRIVATE OpenMP::OpenMP_CXX)
find_library(AINB_DNNL_LIBRARY NAMES dnnl libdnnl.so.2)
if(AINB_DNNL_LIBRARY)
  target_link_libraries(ainb_ml PRIVATE ${AINB_DNNL_LIBRARY})
  target_compile_definitions(ainb_ml PRIVATE AINB_HAVE_DNNL)
else()
  find_package(BLAS)
  if(BLAS_FOUND)
    target_link_libraries(ainb_ml PRIVATE BLAS::BLAS)
  else()
    target_compile_definitions(ainb_ml PRIVATE AINB_GEMM_VIA_TORCH)  # LibTorch's own product
  endif()
endif()
# The shipped models' folder, for tools built anywhere.
set_source_files_properties(predictor.cpp PROPERTIES COMPILE_DEFINITIONS AINB_DEFAULT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
