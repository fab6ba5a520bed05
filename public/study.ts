import '../src/app/study/main.ts';
